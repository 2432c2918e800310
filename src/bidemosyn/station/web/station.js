// The station page: draws the feed and its overlay, sends commands over the WebSocket.
"use strict";
const canvas = document.getElementById("feed");
const ctx = canvas.getContext("2d");
const $ = (id) => document.getElementById(id);
let setup = null, state = null, image = null, socket = null;
let frames = 0, frameTimes = [], drag = null, flash = null, lastCapture = null, pictureVersion = 0;

function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.binaryType = "blob";
  socket.onopen = () => { $("conn").textContent = "connected"; $("conn").className = "good"; };
  socket.onclose = () => { $("conn").textContent = "disconnected, retrying"; $("conn").className = "bad"; setTimeout(connect, 1000); };
  socket.onmessage = (ev) => {
    if (typeof ev.data !== "string") { onFrame(ev.data); return; }
    const msg = JSON.parse(ev.data);
    if (msg.type === "setup") onSetup(msg);
    else if (msg.type === "state") onState(msg);
    else if (msg.type === "error") $("error").textContent = msg.message;
    else if (msg.type === "ok") $("error").textContent = "";
  };
}

function send(cmd) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(cmd));
}

function onFrame(blob) {
  createImageBitmap(blob).then((bmp) => {
    image = bmp; frames += 1;
    const now = performance.now();
    frameTimes.push(now);
    while (frameTimes.length && now - frameTimes[0] > 2000) frameTimes.shift();
    $("frames").textContent = frames;
    $("fps").textContent = (frameTimes.length / 2).toFixed(1);
    draw();
  });
}

function onSetup(msg) {
  setup = msg;
  canvas.width = msg.width; canvas.height = msg.height;
  $("task").textContent = `${msg.task} · ${msg.source} source · grid ${msg.grid[0]}x${msg.grid[1]} per zone · ${msg.out}`;
  $("place-next").hidden = !msg.can_place;
  buildCoverage();
  updateCoverage();
  draw();
}

function onState(msg) {
  state = msg;
  const c = msg.counters;
  $("accepted").textContent = c.accepted; $("rejected").textContent = c.rejected;
  $("total").textContent = c.total; $("rate").textContent = c.per_minute; $("queued").textContent = c.queued;
  $("busy").textContent = c.running ? "cycle running…" : (c.queued ? `${c.queued} queued` : "");
  const auto = $("auto"); auto.textContent = `Auto: ${msg.auto ? "on" : "off"} (a)`; auto.classList.toggle("on", msg.auto);
  if (msg.last) {
    const l = msg.last, el = $("last");
    el.textContent = l.accepted ? `${l.capture}: accepted (${l.timing_ms.total} ms)`
      : `${l.capture}: rejected at ${l.stage}: ${l.reason}${l.detail ? " (" + l.detail.slice(0, 160) + ")" : ""}`;
    el.className = l.accepted ? "accepted" : "rejected";
    if (l.capture !== lastCapture) {
      if (lastCapture !== null || (msg.last_age_s !== null && msg.last_age_s < 2)) flash = {cells: l.cells, ok: l.accepted, t: performance.now()};
      lastCapture = l.capture;
    }
  }
  const pic = msg.picture;
  if (pic && pic.version && pic.version !== pictureVersion) {  // the last cycle's picture, as dataset view draws it
    pictureVersion = pic.version;
    const img = $("last-picture");
    img.onload = () => { $("last-figure").hidden = false; };
    img.src = `/api/last.png?v=${pic.version}`;
    img.dataset.version = String(pic.version); img.dataset.capture = pic.capture || "";
    $("last-caption").textContent = `${pic.capture}: the last cycle's ${msg.last && msg.last.capture === pic.capture && !msg.last.accepted ? "rejection" : "episode"}`;
  }
  const tbody = document.querySelector("#objects tbody");
  tbody.innerHTML = "";
  const objs = msg.view.objects;
  for (const name of (setup ? setup.objects : Object.keys(objs))) {
    const o = objs[name], tr = document.createElement("tr");
    tr.id = `obj-${name}`;
    if (!o) { tr.innerHTML = `<td>${name}</td><td colspan="5" class="bad">not found</td>`; }
    else {
      const yaw = o.symmetric ? `${o.yaw_dev_deg} (axial)` : o.yaw_dev_deg;
      tr.innerHTML = `<td>${name}</td><td>${o.dp_mm[0]}, ${o.dp_mm[1]}</td><td>${o.dist_mm}</td><td>${yaw}</td>` +
        `<td class="cell">${o.cell === null ? "-" : o.cell}</td><td class="${o.inside ? "good" : "bad"}">${o.inside ? "inside" : "outside"}</td>`;
    }
    tbody.appendChild(tr);
  }
  $("perception").textContent = (msg.view.error ? `perception: ${msg.view.error}` : "") + (msg.error ? ` station ${msg.error}` : "");
  const s = msg.suggestion;
  $("suggestion").textContent = s ? Object.entries(s.cells).map(([n, c]) => `${n}: cell ${c}, yaw ${s.yaws_deg[n]} deg`).join("; ") + " (yaw from the demo's)" : "every cell and yaw collected";
  updateCoverage();
  draw();
}

function buildCoverage() {
  const root = $("coverage"); root.innerHTML = "";
  for (const [name, z] of Object.entries(setup.zones)) {
    const div = document.createElement("div"); div.className = "zone";
    let html = `<div>${name} (${z.side})</div><table>`;
    for (let r = 0; r < z.rows; r++) {
      html += "<tr>";
      for (let c = 0; c < z.cols; c++) { const i = r * z.cols + c; html += `<td id="cov-${name}-${i}" title="cell ${i}">${i}</td>`; }
      html += "</tr>";
    }
    div.innerHTML = html + "</table>";
    root.appendChild(div);
  }
  const reasons = document.createElement("div"); reasons.id = "reasons"; root.appendChild(reasons);
}

function updateCoverage() {
  if (!setup || !state) return;
  const cov = state.coverage, notes = [];
  for (const [name, z] of Object.entries(setup.zones)) {
    const here = state.view.objects[name] ? state.view.objects[name].cell : null;
    const next = state.suggestion ? state.suggestion.cells[name] : null;
    const yaws = cov.yaws_deg[name] || [0], pairs = cov.pairs[name] || [];
    for (let i = 0; i < z.rows * z.cols; i++) {
      const td = $(`cov-${name}-${i}`); if (!td) continue;
      const acc = cov.accepted[name].includes(i), rej = cov.rejected[name][String(i)];
      const done = pairs.filter((p) => p[0] === i).map((p) => p[1]);  // yaws collected in this cell
      td.className = acc ? "accepted" : (rej ? "rejected" : (done.length ? "partial" : ""));
      td.textContent = acc ? "✕" : (rej ? "!" : (done.length ? `${done.length}/${yaws.length}` : String(i)));
      td.title = acc ? `cell ${i}: collected` : (rej ? `cell ${i}: rejected, ${rej}` : `cell ${i}`) +
        (yaws.length > 1 && !acc ? ` (yaws collected: ${done.length ? done.join(", ") : "none"} of ${yaws.join(", ")} deg)` : "");
      if (rej && !acc) notes.push(`${name} cell ${i}: ${rej}`);
      if (i === here) td.classList.add("here");
      if (i === next) td.classList.add("next");
    }
  }
  const r = $("reasons"); if (r) r.textContent = notes.join(" · ");
}

function poly(points, close) {
  ctx.beginPath();
  points.forEach(([u, v], i) => (i ? ctx.lineTo(u, v) : ctx.moveTo(u, v)));
  if (close) ctx.closePath();
}

function arrow(from, to, colour, width) {
  const [x0, y0] = from, [x1, y1] = to, a = Math.atan2(y1 - y0, x1 - x0), h = 10;
  ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = width;
  ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
  ctx.beginPath(); ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - h * Math.cos(a - 0.4), y1 - h * Math.sin(a - 0.4));
  ctx.lineTo(x1 - h * Math.cos(a + 0.4), y1 - h * Math.sin(a + 0.4)); ctx.closePath(); ctx.fill();
}

function draw() {
  if (image) ctx.drawImage(image, 0, 0, canvas.width, canvas.height); else { ctx.fillStyle = "#000"; ctx.fillRect(0, 0, canvas.width, canvas.height); }
  if (!setup || !state) return;
  const cov = state.coverage;
  for (const [name, z] of Object.entries(setup.zones)) {
    z.cells.forEach((quad, i) => {
      ctx.lineWidth = 1; ctx.strokeStyle = "rgba(255,255,255,0.55)"; poly(quad, true); ctx.stroke();
      const rej = cov.rejected[name][String(i)];
      if (cov.accepted[name].includes(i)) {
        ctx.strokeStyle = "#ff2a2a"; ctx.lineWidth = 2.5;
        ctx.beginPath(); ctx.moveTo(...quad[0]); ctx.lineTo(...quad[2]); ctx.moveTo(...quad[1]); ctx.lineTo(...quad[3]); ctx.stroke();
      } else if (rej) {
        ctx.fillStyle = "rgba(255,160,0,0.25)"; poly(quad, true); ctx.fill();
      }
    });
  }
  if (flash && performance.now() - flash.t < 900) {
    for (const [name, cell] of Object.entries(flash.cells || {})) {
      const quad = setup.zones[name] && setup.zones[name].cells[cell]; if (!quad) continue;
      ctx.fillStyle = flash.ok ? "rgba(0,255,90,0.45)" : "rgba(255,120,0,0.45)"; poly(quad, true); ctx.fill();
    }
    requestAnimationFrame(draw);
  }
  const s = state.suggestion;
  if (s) {
    for (const [name, o] of Object.entries(s.objects)) {
      const quad = setup.zones[name].cells[s.cells[name]];
      ctx.setLineDash([6, 4]); ctx.strokeStyle = "#e040fb"; ctx.lineWidth = 2; poly(quad, true); ctx.stroke(); ctx.setLineDash([]);
      arrow(o.centre, o.arrow, "#e040fb", 2);
    }
  }
  for (const [name, o] of Object.entries(state.view.objects)) {
    if (o.outline.length) { ctx.strokeStyle = "#00e5ff"; ctx.lineWidth = 2; poly(o.outline, true); ctx.stroke(); }
    arrow(o.centre, o.arrow, "#ffd400", 3);
    ctx.fillStyle = "#ff1744"; ctx.beginPath(); ctx.arc(o.centre[0], o.centre[1], 6, 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = "#fff"; ctx.font = "14px sans-serif"; ctx.fillText(name, o.centre[0] + 9, o.centre[1] - 9);
  }
  if (drag && drag.at) {
    ctx.strokeStyle = "#ff1744"; ctx.lineWidth = 2; ctx.beginPath(); ctx.arc(drag.at[0], drag.at[1], 12, 0, 2 * Math.PI); ctx.stroke();
  }
}

function imagePoint(ev) {
  const r = canvas.getBoundingClientRect();
  return [(ev.clientX - r.left) * canvas.width / r.width, (ev.clientY - r.top) * canvas.height / r.height];
}

canvas.addEventListener("mousedown", (ev) => {
  if (!state || !setup || !setup.can_place) return;
  const [u, v] = imagePoint(ev);
  let best = null, bestD = 30;
  for (const [name, o] of Object.entries(state.view.objects)) {
    const d = Math.hypot(o.centre[0] - u, o.centre[1] - v);
    if (d < bestD) { best = name; bestD = d; }
  }
  if (best) { drag = {name: best, at: [u, v]}; ev.preventDefault(); }
});
canvas.addEventListener("mousemove", (ev) => { if (drag) { drag.at = imagePoint(ev); draw(); } });
window.addEventListener("mouseup", (ev) => {
  if (!drag) return;
  const [u, v] = imagePoint(ev);
  send({type: "move", object: drag.name, u: Math.round(u * 10) / 10, v: Math.round(v * 10) / 10});
  drag = null;
});

$("save").onclick = () => send({type: "save"});
$("auto").onclick = () => send({type: "auto", on: !(state && state.auto)});
$("place-next").onclick = () => send({type: "place_next"});
window.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT") return;
  if (ev.key === "s") send({type: "save"});
  else if (ev.key === "a") send({type: "auto", on: !(state && state.auto)});
  else if (ev.key === "n" && setup && setup.can_place) send({type: "place_next"});
});
connect();
