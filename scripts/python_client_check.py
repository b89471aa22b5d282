"""Calls POST /tvi through a Python client generated from openapi/openapi.json
(scripts/python-client.sh generates it and starts the service with an API key): synchronously,
as a job whose typed answer it reads back, and without the key."""
import json
import sys
import time

from tvi_client import AuthenticatedClient, Client
from tvi_client.api.jobs import job_result, job_status
from tvi_client.api.tvi import compute_tvi
from tvi_client.models import (
    ForceDensityVehicle,
    JobStateName,
    JobStatus,
    MeasuredVehicle,
    Problem,
    TviRequest,
    TviResponse,
)

url, key = sys.argv[1], sys.argv[2]
with open("examples/tvi-request.json") as f:
    request = TviRequest.from_dict(json.load(f))

# The schema's oneOf of a vehicle's sources gives one typed class per source.
kinds = [type(v).__name__ for v in request.vehicles]
assert kinds == ["MeasuredVehicle"] * 2 + ["ForceDensityVehicle"] * 4, kinds
assert isinstance(request.vehicles[0], MeasuredVehicle)
assert isinstance(request.vehicles[2], ForceDensityVehicle)

client = AuthenticatedClient(base_url=url, token=key)
answer = compute_tvi.sync(client=client, body=request)
assert isinstance(answer, TviResponse), f"expected a TviResponse, got {answer!r}"
ranking = [v.id for v in sorted(answer.vehicles, key=lambda v: v.rank.vibration)]
assert ranking == ["T4", "T1", "T2", "T5", "T3", "T6"], ranking
print(f"generated client: POST /tvi ranked {ranking}")

# As a job: the 202's status, then the job's answer, typed as its operation's (JobAnswer).
job = compute_tvi.sync(client=client, body=request, prefer="respond-async")
assert isinstance(job, JobStatus), f"expected a JobStatus, got {job!r}"
for _ in range(600):
    status = job_status.sync(job.id, client=client)
    assert isinstance(status, JobStatus), status
    if status.state in (JobStateName.SUCCEEDED, JobStateName.FAILED):
        break
    time.sleep(0.05)
assert status.state == JobStateName.SUCCEEDED, status
assert status.progress.fraction == 1.0, status.progress
result = job_result.sync(job.id, client=client)
assert isinstance(result, TviResponse), f"expected the job's TviResponse, got {type(result)}"
assert [v.tvi.vibration_db for v in result.vehicles] == [v.tvi.vibration_db for v in answer.vehicles]
print(f"generated client: the job {status.operation} answered a {type(result).__name__}")

# Without the key the same call is a 401 problem, which the client parses too.
refused = compute_tvi.sync_detailed(client=Client(base_url=url), body=request)
assert refused.status_code == 401, refused.status_code
assert isinstance(refused.parsed, Problem), refused.parsed
print("generated client: without the key, 401", refused.parsed.type_)
