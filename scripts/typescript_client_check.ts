// Calls POST /tvi through a TypeScript client generated from openapi/openapi.json by
// openapi-generator's typescript-fetch (scripts/typescript-client.sh generates it, compiles this
// file with it and starts the service with an API key): synchronously, as a job whose typed
// answer it reads back, and without the key.
import { readFileSync } from "fs";
import {
  Configuration,
  JobsApi,
  JobStateName,
  JobStatusFromJSON,
  ResponseError,
  TviApi,
  TviRequestFromJSON,
  TviResponse,
  instanceOfTviResponse,
} from "./client";

function check(condition: boolean, message: string): asserts condition {
  if (!condition) {
    throw new Error(message);
  }
}

async function main(url: string, key: string): Promise<void> {
  const configuration = new Configuration({ basePath: url, accessToken: key });
  const tvi = new TviApi(configuration);
  const jobs = new JobsApi(configuration);
  const request = TviRequestFromJSON(JSON.parse(readFileSync("examples/tvi-request.json", "utf8")));
  check(request.vehicles.length === 6, `read ${request.vehicles.length} vehicles`);

  const answer = await tvi.computeTvi({ tviRequest: request });
  check(instanceOfTviResponse(answer), `expected a TviResponse, got ${JSON.stringify(answer).slice(0, 200)}`);
  const full = answer as TviResponse;
  const ranking = [...full.vehicles].sort((a, b) => a.rank.vibration - b.rank.vibration).map((v) => v.id);
  check(ranking.join() === "T4,T1,T2,T5,T3,T6", `ranking ${ranking}`);
  console.log(`generated TypeScript client: POST /tvi ranked ${ranking.join(", ")}`);

  // As a job: the 202's status (typed by hand: the client's method types the 200), then the
  // job's answer, typed as its operation's (JobAnswer).
  const submitted = await tvi.computeTviRaw({ tviRequest: request, prefer: "respond-async" });
  check(submitted.raw.status === 202, `submission answered ${submitted.raw.status}`);
  const job = JobStatusFromJSON(await submitted.raw.json());
  let status = job;
  for (let i = 0; i < 600 && status.state !== JobStateName.Succeeded && status.state !== JobStateName.Failed; i++) {
    await new Promise((resolve) => setTimeout(resolve, 50));
    status = await jobs.jobStatus({ id: job.id });
  }
  check(status.state === JobStateName.Succeeded, `job ${JSON.stringify(status)}`);
  check(status.progress.fraction === 1, `progress ${JSON.stringify(status.progress)}`);
  const result = await jobs.jobResult({ id: job.id });
  check(instanceOfTviResponse(result), "the job's answer is not a TviResponse");
  const fromJob = (result as TviResponse).vehicles.map((v) => v.tvi.vibrationDb);
  check(fromJob.join() === full.vehicles.map((v) => v.tvi.vibrationDb).join(), `job TVIs ${fromJob}`);
  console.log(`generated TypeScript client: the job ${status.operation} answered a TviResponse`);

  // Without the key: a 401 problem.
  try {
    await new TviApi(new Configuration({ basePath: url })).computeTvi({ tviRequest: request });
    check(false, "answered without the key");
  } catch (error) {
    check(error instanceof ResponseError, `${error}`);
    const problem = await (error as ResponseError).response.json();
    check(error.response.status === 401 && problem.type === "/problems/unauthorized", JSON.stringify(problem));
    console.log(`generated TypeScript client: without the key, 401 ${problem.type}`);
  }
}

main(process.argv[2], process.argv[3]).catch((error) => {
  console.error(error);
  process.exit(1);
});
