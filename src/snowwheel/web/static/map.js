// snowwheel map tab: a map store's verdict (or probability of go) for one day, drawn on a <canvas> with its
// legend (no tile server needed, no script from elsewhere: it works offline); a click on a cell shows its inputs
// and the full model's answer for them. Where the server names a base layer (snowwheel serve --base-layer, an
// XYZ tile URL) and the map is in latitude/longitude, its tiles are drawn on a canvas under the map, each in
// horizontal strips so that Web Mercator's latitude scale is followed, and the cells over them translucent;
// tiles that do not load are left out and a note says so. Uses only the documented JSON API (/openapi.json):
// GET /api/basemap, GET /api/maps, GET /api/maps/{store}/layer, GET /api/maps/{store}/cell, POST /api/drive.
// Loaded after app.js (post(), showErrors()) and machine.js (the tabs).
"use strict";
(function () {
  const $ = (id) => document.getElementById(id);
  const NO_VALUE = 255;
  let stores = [], layer = null, codes = null, picked = null, seq = 0, cellSeq = 0, started = false;
  let base = { url: null }, baseDrawn = 0;
  const tiles = new Map();   // tile URL -> {img, state: "loading" | "ok" | "failed"}
  const TILE_STRIPS = 16, MAX_TILES = 64, CELL_ALPHA = 0.7;
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
  const INPUT_LABELS = { snow_depth_m: ["snow depth", 3], snow_density_kg_m3: ["snow density", 1],
                         liquid_water: ["liquid water (volume fraction)", 4], slope_pct: ["slope (uphill)", 1] };
  const NUMBER_LABELS = { spare_drawbar_pull_N: ["spare drawbar pull", 0], max_slope_pct: ["steepest slope", 1],
                          motion_resistance_N: ["motion resistance", 0], rut_depth_m: ["rut depth", 3],
                          clearance_margin_m: ["clearance margin", 3] };
  const fmt = (v, d) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));
  const VAR_LABELS = { verdict_class: "verdict", probability_of_go: "probability of go",
                       go_class: "go class (the map's --go-if rule)" };
  const varLabel = (v) => VAR_LABELS[v] || v;
  const leadQuery = () => ($("map_lead_box").hidden ? "" : `&lead=${encodeURIComponent($("map_lead").value || "0")}`);

  function bump(key) { document.body.dataset[key] = String(Number(document.body.dataset[key] || 0) + 1); }

  function hex(c) { return [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16)); }

  function rampColour(p) {  // the layer's ramp, linear between its stops
    const r = layer.ramp;
    for (let k = 1; k < r.length; k++) {
      if (p <= r[k].p) {
        const t = (p - r[k - 1].p) / (r[k].p - r[k - 1].p), a = hex(r[k - 1].colour), b = hex(r[k].colour);
        return "#" + a.map((v, i) => Math.round(v * (1 - t) + b[i] * t).toString(16).padStart(2, "0")).join("");
      }
    }
    return r[r.length - 1].colour;
  }

  function colourOf(code) {
    if (code === NO_VALUE) return null;
    if (layer.var !== "probability_of_go") {   // a class with CF flags: verdict_class or an ensemble's go_class
      const e = layer.legend.find((l) => l.value === code);
      return e ? e.colour : null;
    }
    return rampColour(code * layer.scale);
  }

  function edges(values) {  // cell edges: midpoints between centres, half a step beyond the ends
    const n = values.length;
    if (n === 1) return [values[0] - 0.5, values[0] + 0.5];
    const e = [values[0] - (values[1] - values[0]) / 2];
    for (let k = 1; k < n; k++) e.push((values[k - 1] + values[k]) / 2);
    e.push(values[n - 1] + (values[n - 1] - values[n - 2]) / 2);
    return e;
  }

  const lonlatMap = () => /degree/.test(layer.x.units) && /degree/.test(layer.y.units);

  function geometry() {
    const xe = edges(layer.x.values), ye = edges(layer.y.values);
    const x0 = Math.min(...xe), x1 = Math.max(...xe), y0 = Math.min(...ye), y1 = Math.max(...ye);
    const squash = lonlatMap() ? Math.cos((y0 + y1) / 2 * Math.PI / 180) : 1;   // a degree of longitude is shorter
    const aspect = (y1 - y0) / ((x1 - x0) * squash);               // height over width, true to the ground
    const maxH = Math.max(160, Math.round(window.innerHeight * 0.75));   // the whole map in the window
    let W = Math.max(160, Math.floor($("map_frame").clientWidth)), H = Math.round(W * aspect);
    if (H > maxH) { W = Math.max(80, Math.round(maxH / aspect)); H = maxH; }
    return { xe, ye, x0, x1, y0, y1, W, H,
             X: (v) => (v - x0) / (x1 - x0) * W, Y: (v) => (y1 - v) / (y1 - y0) * H };
  }

  const mercY = (lat, n) => {   // Web Mercator tile row (fractional) of a latitude at 2^z = n tiles
    const r = Math.max(-85.05112878, Math.min(85.05112878, lat)) * Math.PI / 180;
    return (1 - Math.log(Math.tan(r) + 1 / Math.cos(r)) / Math.PI) / 2 * n;
  };
  const mercLat = (y, n) => { const t = Math.PI - 2 * Math.PI * y / n; return Math.atan(Math.sinh(t)) * 180 / Math.PI; };

  function baseNote(text) { $("map_base_note").textContent = text; }

  function baseTiles(g) {   // the tiles (z, column, row) that cover the map, at most MAX_TILES, at about its scale
    const span = g.x1 - g.x0;
    let z = Math.max(0, Math.min(base.max_zoom || 19, Math.round(Math.log2(g.W / 256 * 360 / span))));
    for (;; z--) {
      const n = 2 ** z, c0 = Math.floor((g.x0 + 180) / 360 * n), c1 = Math.floor((g.x1 + 180) / 360 * n);
      const r0 = Math.floor(mercY(g.y1, n)), r1 = Math.floor(mercY(g.y0, n));
      if ((c1 - c0 + 1) * (r1 - r0 + 1) <= MAX_TILES || z === 0) return { z, n, c0, c1, r0: Math.max(r0, 0), r1: Math.min(r1, n - 1) };
    }
  }

  function drawTile(ctx, g, t, col, row, img) {   // one tile, in strips of its rows of pixels
    const lonA = col / t.n * 360 - 180, lonB = (col + 1) / t.n * 360 - 180, xa = g.X(lonA), w = g.X(lonB) - xa;
    const h = img.naturalHeight || 256, sh = h / TILE_STRIPS;
    for (let k = 0; k < TILE_STRIPS; k++) {
      const ya = g.Y(mercLat(row + k / TILE_STRIPS, t.n)), yb = g.Y(mercLat(row + (k + 1) / TILE_STRIPS, t.n));
      ctx.drawImage(img, 0, k * sh, img.naturalWidth || 256, sh, xa, ya, w, yb - ya + 0.5);
    }
  }

  function drawBase(g) {   // the base layer under the map; true where a tile is drawn or still loading
    const bc = $("map_base");
    if (!base.url || !lonlatMap()) {
      bc.hidden = true;
      baseNote(base.url ? "base layer: not drawn under a map that is not in latitude/longitude (its tiles are)" : "");
      return false;
    }
    bc.hidden = false; bc.width = g.W; bc.height = g.H;
    const ctx = bc.getContext("2d"), t = baseTiles(g);
    let ok = 0, failed = 0, all = 0;
    for (let row = t.r0; row <= t.r1; row++) {
      for (let col = t.c0; col <= t.c1; col++) {
        all++;
        const wrapped = ((col % t.n) + t.n) % t.n;
        const src = base.url.replace("{z}", t.z).replace("{x}", wrapped).replace("{y}", row);
        let e = tiles.get(src);
        if (!e) {
          e = { img: new Image(), state: "loading" };
          tiles.set(src, e);
          // a tile that loads changes the base canvas only; the cells are redrawn (opaque) once none can load
          e.img.onload = () => { e.state = "ok"; if (layer) drawBase(geometry()); };
          e.img.onerror = () => { e.state = "failed"; if (layer && !drawBase(geometry())) draw(); };
          e.img.src = src;   // no crossOrigin: the base canvas is never read back
        }
        if (e.state === "ok") { drawTile(ctx, g, t, col, row, e.img); ok++; }
        if (e.state === "failed") failed++;
      }
    }
    const att = base.attribution ? ` (${base.attribution})` : "";
    baseNote(failed === all ? `base layer not reachable: the map is drawn without it${att}` :
             `base layer: ${ok} of ${all} tiles at zoom ${t.z}${failed ? `, ${failed} not reachable` : ""}${att}`);
    document.body.dataset.baseTiles = String(ok);
    document.body.dataset.baseTilesFailed = String(failed);
    if (ok + failed === all && baseDrawn !== ok + 1000 * failed) { baseDrawn = ok + 1000 * failed; bump("baseUpdates"); }
    if (failed === all) bc.hidden = true;
    return failed < all;
  }

  function draw() {
    if (!layer) return;
    const g = geometry(), cv = $("map_canvas"), ctx = cv.getContext("2d");
    cv.width = g.W; cv.height = g.H;
    const under = drawBase(g);
    if (under) ctx.globalAlpha = CELL_ALPHA;   // the cells translucent over the base layer
    else { ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, g.W, g.H); }
    const nx = layer.x.values.length, ny = layer.y.values.length;
    for (let j = 0; j < ny; j++) {
      const ya = g.Y(g.ye[j]), yb = g.Y(g.ye[j + 1]);
      for (let i = 0; i < nx; i++) {
        const c = colourOf(codes[j * nx + i]);
        if (!c) continue;
        const xa = g.X(g.xe[i]), xb = g.X(g.xe[i + 1]);
        ctx.fillStyle = c;
        // whole pixels, one past the far edge, so that neighbouring cells leave no seam
        ctx.fillRect(Math.floor(Math.min(xa, xb)), Math.floor(Math.min(ya, yb)),
                     Math.ceil(Math.abs(xb - xa)) + 1, Math.ceil(Math.abs(yb - ya)) + 1);
      }
    }
    ctx.globalAlpha = 1;
    if (picked) {
      const [i, j] = picked;
      ctx.strokeStyle = "#000000"; ctx.lineWidth = 2;
      const xa = g.X(g.xe[i]), xb = g.X(g.xe[i + 1]), ya = g.Y(g.ye[j]), yb = g.Y(g.ye[j + 1]);
      ctx.strokeRect(Math.min(xa, xb) + 1, Math.min(ya, yb) + 1, Math.abs(xb - xa) - 2, Math.abs(yb - ya) - 2);
    }
    const ext = (a) => `${a.name} ${Math.min(...a.values).toFixed(3)} to ${Math.max(...a.values).toFixed(3)}` +
      (a.units ? ` ${a.units}` : "");
    $("map_extent").textContent = `${ext(layer.x)}; ${ext(layer.y)}` +
      (layer.crs_epsg ? ` (EPSG:${layer.crs_epsg})` : "") + `; ${nx} × ${ny} cells; north up`;
  }

  function index(edgesArr, v) {  // the cell whose edges hold v (edges increasing or decreasing)
    for (let k = 0; k + 1 < edgesArr.length; k++) {
      const a = edgesArr[k], b = edgesArr[k + 1];
      if ((v >= Math.min(a, b)) && (v <= Math.max(a, b))) return k;
    }
    return -1;
  }

  function legend() {
    const items = layer.legend.map((l) =>
      `<li data-value="${l.value}" data-colour="${esc(l.colour)}"><span class="swatch" style="background:${esc(l.colour)}">` +
      `</span>${esc(l.text)}${l.cells !== undefined ? ` <small class="hint">(${l.cells} cells)</small>` : ""}</li>`);
    if (layer.no_value_cells) {
      items.push(`<li data-value="${NO_VALUE}"><span class="swatch" style="background:#ffffff"></span>no value ` +
                 `<small class="hint">(${layer.no_value_cells} cells)</small></li>`);
    }
    $("map_legend").innerHTML = `<ul>${items.join("")}</ul>`;
  }

  function warnings(list) {
    $("map_warnings").innerHTML = list && list.length ? "<ul>" + list.map((w) => `<li>${esc(w)}</li>`).join("") + "</ul>" : "";
  }

  function clearCell() {
    $("map_cell").innerHTML = ""; $("map_drive_verdict").textContent = "–"; $("map_drive_verdict").className = "";
    delete $("map_drive_verdict").dataset.verdict; $("map_drive_reason").textContent = "";
    $("map_drive_note").textContent = "";
  }

  function mapError(payload) {
    $("map_error").textContent = ""; showErrors(payload, '.maperr[data-mapfield="FIELD"]', "map_error");   // app.js
  }

  async function getJSON(url) {
    const r = await fetch(url);
    let p = null;
    try { p = await r.json(); } catch (e) { p = { detail: `HTTP ${r.status}` }; }
    if (!r.ok) { const err = new Error("http " + r.status); err.payload = p; throw err; }
    return p;
  }

  async function load() {
    const mine = ++seq;
    const name = $("map_store").value, day = $("map_day").value || "0", v = $("map_var").value;
    $("map_error").textContent = ""; $("map_error").classList.remove("show");
    $("map_status").textContent = "loading…"; document.body.dataset.mapState = "busy";
    try {
      const d = await getJSON(`/api/maps/${encodeURIComponent(name)}/layer?day=${encodeURIComponent(day)}` +
                              (v ? `&var=${encodeURIComponent(v)}` : "") + leadQuery());
      if (mine !== seq) return;
      layer = d;
      const raw = atob(d.classes);
      codes = new Uint8Array(raw.length);
      for (let k = 0; k < raw.length; k++) codes[k] = raw.charCodeAt(k);
      picked = null; clearCell();
      draw(); legend(); warnings(d.warnings);
      $("map_status").textContent = `${d.date}${d.lead_label ? " " + d.lead_label : ""}${d.date ? ", " : ""}` +
        varLabel(d.var) + (d.members ? ` over ${d.members} members` : "");
      document.body.dataset.mapState = "ready";
    } catch (e) {
      if (mine !== seq) return;
      layer = null; codes = null;
      const cv = $("map_canvas"); cv.getContext("2d").clearRect(0, 0, cv.width, cv.height);
      $("map_base").hidden = true; baseNote("");
      $("map_legend").innerHTML = ""; warnings([]); clearCell();
      mapError(e.payload || { detail: String(e) });
      $("map_status").textContent = "error"; document.body.dataset.mapState = "error";
    }
    bump("mapUpdates");
  }

  function table(rows) {
    return `<table><tbody>${rows.map(([k, label, value, unit]) =>
      `<tr data-key="${esc(k)}"><th>${esc(label)}${unit && unit !== "1" ? " (" + esc(unit) + ")" : ""}</th>` +
      `<td>${esc(value)}</td></tr>`).join("")}</tbody></table>`;
  }

  async function pick(i, j) {
    const mine = ++cellSeq;
    picked = [i, j]; draw(); clearCell();
    document.body.dataset.mapCellState = "busy";
    try {
      const c = await getJSON(`/api/maps/${encodeURIComponent(layer.store)}/cell?day=${layer.day}&x=${i}&y=${j}` +
                              (layer.lead === null || layer.lead === undefined ? "" : `&lead=${layer.lead}`));
      if (mine !== cellSeq) return;
      const rows = [["where", "cell", `${c.x.name} ${c.x.value}, ${c.y.name} ${c.y.value} (x ${i}, y ${j})`, ""]];
      if (c.members) {
        rows.push(["member_verdicts", `verdicts of the ${c.members} members`,
                   Object.entries(c.member_verdicts).map(([k, n]) => `${k} ${n}`).join(", "), ""]);
        if (c.go_class) rows.push(["go_class", "go class", `${c.go_class.text} (${c.go_class.rule})`, ""]);
        rows.push(["member", "member shown below", `${c.member.name} ${c.member.value} (the first that is not go)`, ""]);
      }
      rows.push(["verdict", "map verdict", c.verdict, ""], ["reason", "map reason", c.reason, ""]);
      if (c.probability_of_go !== undefined) rows.push(["probability_of_go", "probability of go", fmt(c.probability_of_go, 3), ""]);
      for (const [k, e] of Object.entries(c.inputs)) rows.push([k, (INPUT_LABELS[k] || [k])[0], fmt(e.value, (INPUT_LABELS[k] || [0, 3])[1]), e.units]);
      for (const [k, e] of Object.entries(c.numbers)) rows.push([k, (NUMBER_LABELS[k] || [k])[0], fmt(e.value, (NUMBER_LABELS[k] || [0, 3])[1]), e.units]);
      const own = (c.warnings || []).filter((w) => w.startsWith("this cell: ")).map((w) => w.slice(11));
      if (own.length) rows.push(["cell_warnings", "warnings on this cell", own.join("; "), ""]);
      $("map_cell").innerHTML = table(rows);
      $("map_drive_note").textContent = c.drive_note;
      if (!c.drive_request) { $("map_drive_verdict").textContent = "no answer"; document.body.dataset.mapCellState = "ready"; bump("mapCellUpdates"); return; }
      $("map_drive_verdict").textContent = "solving…";
      const d = await (await post("/api/drive", c.drive_request)).json();   // app.js's post
      if (mine !== cellSeq) return;
      $("map_drive_verdict").textContent = d.verdict === "go" ? "GO" : "NO-GO";
      $("map_drive_verdict").className = d.verdict; $("map_drive_verdict").dataset.verdict = d.verdict;
      $("map_drive_reason").textContent = d.reason + (d.notes && d.notes.length ? " · " + d.notes.join(" · ") : "");
      $("map_drive_reason").dataset.spare = d.spare_drawbar_pull_N === null ? "" : String(d.spare_drawbar_pull_N);
      document.body.dataset.mapCellState = "ready";
    } catch (e) {
      if (mine !== cellSeq) return;
      mapError(e.payload || { detail: String(e) });
      $("map_drive_verdict").textContent = "error";
      document.body.dataset.mapCellState = "error";
    }
    bump("mapCellUpdates");
  }

  function click(ev) {
    if (!layer) return;
    const g = geometry(), r = $("map_canvas").getBoundingClientRect();
    const px = (ev.clientX - r.left) * g.W / r.width, py = (ev.clientY - r.top) * g.H / r.height;
    const vx = g.x0 + px / g.W * (g.x1 - g.x0), vy = g.y1 - py / g.H * (g.y1 - g.y0);
    const i = index(g.xe, vx), j = index(g.ye, vy);
    if (i >= 0 && j >= 0) pick(i, j);
  }

  function fillStore() {
    const s = stores.find((t) => t.name === $("map_store").value);
    $("map_day").innerHTML = ""; $("map_var").innerHTML = ""; $("map_lead").innerHTML = "";
    if (!s || !s.ok) { mapError({ detail: s ? s.error : "no store" }); document.body.dataset.mapState = "error"; bump("mapUpdates"); return false; }
    s.days.forEach((d, k) => $("map_day").add(new Option(d || "(no time axis)", String(k))));
    const leads = s.leads || [];
    leads.forEach((l, k) => $("map_lead").add(new Option(l, String(k))));
    $("map_lead_box").hidden = !leads.length;
    for (const v of s.variables) {
      $("map_var").add(new Option(varLabel(v), v, false, v === s.variables[s.variables.length - 1]));
    }
    $("map_info").textContent = `${s.machine}; ${s.method}; ${s.passes} pass${s.passes > 1 ? "es" : ""}` +
      (s.members ? `; an ensemble of ${s.members} members` : "") + (leads.length ? `, ${leads.length} leads` : "");
    return true;
  }

  async function start() {
    started = true;
    try {
      base = await getJSON("/api/basemap");
    } catch (e) { base = { url: null }; }
    try {
      stores = await getJSON("/api/maps");
    } catch (e) { mapError(e.payload || { detail: String(e) }); document.body.dataset.mapState = "error"; bump("mapUpdates"); return; }
    if (!stores.length) {
      $("map_status").textContent = "no map stores: start the server with snowwheel serve --maps DIR";
      document.body.dataset.mapState = "empty"; bump("mapUpdates"); return;
    }
    for (const s of stores) $("map_store").add(new Option(s.name + (s.ok ? "" : " (refused)"), s.name));
    if (fillStore()) load();
  }

  function show() {
    for (const [tab, panel] of [["tab_wheel", "wheel_tab"], ["tab_machine", "machine_tab"]]) {
      $(tab).setAttribute("aria-selected", "false"); $(panel).hidden = true;
    }
    $("tab_map").setAttribute("aria-selected", "true"); $("map_tab").hidden = false;
    if (!started) start(); else draw();
  }

  function init() {
    $("tab_map").addEventListener("click", () => {
      show(); history.replaceState(null, "", location.pathname + location.search + "#map");
    });
    window.addEventListener("hashchange", () => { if (location.hash === "#map") show(); });
    $("map_store").addEventListener("change", () => { if (fillStore()) load(); });
    $("map_day").addEventListener("change", load);
    $("map_lead").addEventListener("change", load);
    $("map_var").addEventListener("change", load);
    $("map_canvas").addEventListener("click", click);
    window.addEventListener("resize", () => { if (!$("map_tab").hidden) draw(); });
    document.body.dataset.mapTab = "ready";
    if (location.hash === "#map") show();
  }

  init();
})();
