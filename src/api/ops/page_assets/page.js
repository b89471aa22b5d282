// The page for engineers: reads a CSV or JSON body, calls POST /tvi (JSON for the table, as a
// job with its progress; SVG for the figure) and GET /profiles/{id} (SVG), as any client would.
// No framework, no build.
"use strict";

const $ = (id) => document.getElementById(id);

function authorization() {
  const key = $("key").value.trim();
  return key ? { authorization: `Bearer ${key}` } : {};
}

function looksLikeCsv(text) {
  return !text.trimStart().startsWith("{");
}

// GET /profiles answers {"profiles": [...]}; with API keys on, the list fills once a key is given.
async function loadProfiles() {
  const response = await fetch("profiles", { headers: authorization() });
  if (!response.ok) return;
  const { profiles } = await response.json();
  const select = $("profile");
  select.querySelectorAll("option:not([value=''])").forEach((option) => option.remove());
  for (const profile of profiles) {
    const option = document.createElement("option");
    option.value = profile.id;
    option.textContent = profile.id + (profile.latest ? " (latest)" : "");
    $("profile").append(option);
  }
}

/// The request for the chosen options: a CSV body takes them in the query, a JSON body in itself.
function request(text) {
  const profile = $("profile").value;
  const reference = $("reference").value.trim();
  if (looksLikeCsv(text)) {
    const query = new URLSearchParams();
    if (profile) query.set("profile", profile);
    if (reference) query.set("reference_vehicle", reference);
    if ($("ignore-outside").checked) query.set("outside_bands", "ignore");
    return { url: `tvi?${query}`, type: "text/csv", body: text };
  }
  const body = JSON.parse(text);
  if (profile) body.profile = profile;
  if (reference) body.reference_vehicle = reference;
  return { url: "tvi", type: "application/json", body: JSON.stringify(body) };
}

function showProblem(problem) {
  $("results").hidden = true;
  $("problem").hidden = false;
  $("problem-detail").textContent = `${problem.title ?? "Error"}: ${problem.detail ?? ""}`;
  const list = $("problem-errors");
  list.replaceChildren();
  for (const error of problem.errors ?? []) {
    const item = document.createElement("li");
    item.textContent = `${error.pointer || "(the whole body)"}: ${error.detail}`;
    list.append(item);
  }
}

function cell(row, text, className) {
  const td = document.createElement("td");
  td.textContent = text;
  if (className) td.className = className;
  row.append(td);
}

function showRanking(answer) {
  const vehicles = [...answer.vehicles].sort(
    (a, b) => a.rank.vibration - b.rank.vibration || a.id.localeCompare(b.id));
  const body = $("ranking").querySelector("tbody");
  body.replaceChildren();
  for (const v of vehicles) {
    const row = document.createElement("tr");
    if (v.id === answer.reference_vehicle) row.className = "reference";
    cell(row, v.rank.vibration);
    cell(row, v.id);
    cell(row, v.label ?? "");
    cell(row, v.tvi.vibration_db.toFixed(1));
    cell(row, v.delta_tvi.vibration_db.toFixed(1));
    cell(row, v.class.vibration, v.class.vibration);
    cell(row, v.tvi.noise_dba.toFixed(1));
    cell(row, v.delta_tvi.noise_db.toFixed(1));
    cell(row, v.class.noise, v.class.noise);
    cell(row, v.rank.noise);
    body.append(row);
  }
  const profile = answer.profile?.id ?? "";
  const transposed = answer.transposition ? `, transposed to ${answer.transposition.to}` : "";
  $("summary").textContent =
    `${vehicles.length} vehicles, profile ${profile}, reference ${answer.reference_vehicle}${transposed}.`;
  showTransposition(answer.transposition, answer.vehicles);
  $("problem").hidden = true;
  $("results").hidden = false;
}

/// A ground in words: a homogeneous soil by its speeds, a layered one by each layer over its
/// half-space.
function describeGround(ground) {
  const soil = (s) => `c_s ${s.s_wave_m_s.toFixed(0)} m/s, c_p ${s.p_wave_m_s.toFixed(0)} m/s, ` +
    `ζ ${(100 * (s.damping_ratio ?? 0)).toFixed(1)} %`;
  if (!ground.layers) return soil(ground);
  const layers = ground.layers.map((l) => `${l.thickness_m.toFixed(2)} m of ${soil(l)}`);
  return `${layers.join("; ")} over ${soil(ground.halfspace)}`;
}

function signed(value) {
  return (value >= 0 ? "+" : "−") + Math.abs(value).toFixed(1);
}

/// The sites of a transposition and, per measured vehicle, its ΔTVI as measured beside the
/// transposed one: what moved a vehicle's class.
function showTransposition(transposition, results) {
  $("transposition").hidden = !transposition;
  const sites = $("transposition-sites").querySelector("tbody");
  const vehicles = $("transposition-vehicles").querySelector("tbody");
  sites.replaceChildren();
  vehicles.replaceChildren();
  if (!transposition) return;
  $("transposition-summary").textContent =
    `Each measured force density is corrected per band by L_F,model(${transposition.to}) − ` +
    "L_F,model(its site) of the vehicle's model: the classes and ranks above are the transposed ones.";
  const entries = Object.entries(transposition.sites);
  if (transposition.target_site) entries.push([`${transposition.to} (target)`, transposition.target_site]);
  for (const [id, site] of entries) {
    const row = document.createElement("tr");
    cell(row, id);
    cell(row, describeGround(site.ground));
    const identification = site.identification;
    cell(row, identification ? `identified from its TM_L (${identification.evaluations} evaluations)` : "given");
    cell(row, identification ? identification.rms_misfit_db.toFixed(2) : "");
    sites.append(row);
  }
  const transposed = new Map(results.map((r) => [r.id, r.delta_tvi]));
  for (const v of transposition.vehicles) {
    const now = transposed.get(v.id);
    const row = document.createElement("tr");
    const measuredAt = [...new Set(v.measurements.map((m) => m.site))].join(", ");
    cell(row, v.id);
    cell(row, measuredAt);
    cell(row, v.model_from);
    cell(row, signed(v.as_measured.delta_tvi.vibration_db));
    cell(row, signed(now.vibration_db));
    cell(row, v.as_measured.class.vibration, v.as_measured.class.vibration);
    cell(row, signed(v.as_measured.delta_tvi.noise_db));
    cell(row, signed(now.noise_db));
    cell(row, v.as_measured.class.noise, v.as_measured.class.noise);
    vehicles.append(row);
  }
}

/// An SVG answer shown as an image (an image runs no script, whatever the labels hold); the
/// blob, for a download.
async function showFigure(img, response) {
  if (!response.ok) return null;
  const blob = new Blob([await response.text()], { type: "image/svg+xml" });
  if (img.src) URL.revokeObjectURL(img.src);
  img.src = URL.createObjectURL(blob);
  return blob;
}

/// A download link for `blob` (fetched with the page's API key, which a plain link would not
/// send), its size in its text; hidden while there is none.
function offerDownload(anchor, blob) {
  if (anchor.href) URL.revokeObjectURL(anchor.href);
  anchor.removeAttribute("href");
  anchor.hidden = !blob;
  if (!blob) return;
  anchor.href = URL.createObjectURL(blob);
  const label = anchor.textContent.replace(/ —.*$/, "");
  anchor.textContent = `${label} — ${(blob.size / 1024).toFixed(1)} kB`;
}

/// The same request's answer as `accept`, as a blob; none when it failed.
async function answerAs(url, headers, body, accept) {
  const response = await fetch(url, { method: "POST", headers: { ...headers, accept }, body });
  return response.ok ? await response.blob() : null;
}

// Every computation is sent as a job (Prefer: respond-async, RFC 7240): answered at once when it
// ends within a second, else looked at until it ends, its progress shown on the way.
const JOB_PREFERENCE = "respond-async, wait=1";
const JOB_LOOK_EVERY_MS = 250;

function showJob(job) {
  $("job").hidden = false;
  const { frequencies_done: done, frequencies_planned: planned, fraction } = job.progress;
  const bar = $("job-progress");
  bar.value = fraction;
  $("job-status").textContent = `${job.state}: ${done} of ${planned} model frequencies computed`;
}

/// The answer of a POST sent as a job: its own answer when it ended within the wait, else the
/// job's result once the job has ended.
async function postAsJob(url, headers, body) {
  const response = await fetch(url, {
    method: "POST", headers: { ...headers, prefer: JOB_PREFERENCE }, body });
  if (response.status !== 202) return response;
  const job = `jobs/${encodeURIComponent((await response.json()).id)}`;
  try {
    for (;;) {
      await new Promise((resolve) => setTimeout(resolve, JOB_LOOK_EVERY_MS));
      const look = await fetch(job, { headers: authorization() });
      if (!look.ok) return look;
      const status = await look.json();
      showJob(status);
      if (status.result) return await fetch(`${job}/result`, { headers: authorization() });
    }
  } finally {
    $("job").hidden = true;
  }
}

// A problem on screen belongs to the request that got it: each new one starts without it.
function clearProblem() {
  $("problem").hidden = true;
  $("problem-detail").textContent = "";
  $("problem-errors").replaceChildren();
}

async function compute() {
  $("status").textContent = "computing…";
  clearProblem();
  try {
    let text = $("body").value;
    const file = $("file").files[0];
    if (!text.trim() && file) text = await file.text();
    if (!text.trim()) throw new Error("give a CSV or JSON body first");
    const { url, type, body } = request(text);
    const headers = { "content-type": type, ...authorization() };
    const response = await postAsJob(url, headers, body);
    const answer = await response.json();
    if (!response.ok) {
      showProblem(answer);
      $("status").textContent = "";
      return;
    }
    showRanking(answer);
    $("status").textContent = "";
    const svg = { ...headers, accept: "image/svg+xml" };
    const figure = await showFigure($("figure"), await fetch(url, { method: "POST", headers: svg, body }));
    offerDownload($("download-figure"), figure);
    offerDownload($("download-report"), await answerAs(url, headers, body, "text/html"));
    offerDownload($("download-csv"), await answerAs(url, headers, body, "text/csv"));
    // A named profile's weightings are GET /profiles/{id}; a site profile's or a custom
    // weighting's exist only in this answer: the same request draws them (?figure=weightings).
    const named = !["site", "custom"].includes(answer.profile.id);
    const profile = $("profile").value || `${answer.profile.id}@${answer.profile.version}`;
    await showFigure($("profile-figure"), named
      ? await fetch(`profiles/${encodeURIComponent(profile)}`,
        { headers: { accept: "image/svg+xml", ...authorization() } })
      : await fetch(`${url}${url.includes("?") ? "&" : "?"}figure=weightings`,
        { method: "POST", headers: svg, body }));
  } catch (error) {
    $("status").textContent = String(error.message ?? error);
  }
}

$("file").addEventListener("change", async () => {
  const file = $("file").files[0];
  if (file) $("body").value = await file.text();
});
$("compute").addEventListener("click", compute);
$("key").addEventListener("change", loadProfiles);
loadProfiles();
