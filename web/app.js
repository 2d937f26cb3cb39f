/* web/app.js: the isohyp web app (`isohyp serve`; thesis §5.2, figures 5.8-5.10).
 * Steps: Files (the inputs, their bounds on the map, a CRS for a file without one),
 * Background (OpenStreetMap, OpenTopoMap, a custom URL, or plain when offline), Area (a
 * polygon drawn on the map with the small tool below, saved by the server), Test tile (a
 * tile of a file and its neighbours), Parameters (the server's options table and the
 * equivalent `isohyp map` command), Preview (contours over a hillshade, streamed by the
 * server as Server-Sent Events, with the score S_λ in the map's corner, and the base map's
 * other layers (vegetation, water, buildings, vector data, cliffs, boulders, north lines)
 * from the server's map run, drawn in the ISOM colours and area patterns of GET
 * /api/styles, each with a toggle in the map's layer control), Generate (the whole
 * map under the server's output folder, with progress, the time left and cancel).
 * The access token comes from the page's address (?token=...) and goes with every API
 * call as "Authorization: Bearer". window.isohyp exposes the state for the browser tests. */
(function () {
  'use strict';

  const params = new URLSearchParams(location.search);
  const token = params.get('token') || sessionStorage.getItem('isohyp-token') || '';
  if (token) sessionStorage.setItem('isohyp-token', token);

  const state = {
    files: [], options: [], values: {}, file: null, tile: null, tiles: null,
    area: null, preview: null, previewCount: 0, lastResult: null, generate: false, styles: {},
    symbolFactor: {}, // scale -> the factor of the symbols' mm there (/api/styles "scales")
  };
  const $ = (sel) => document.querySelector(sel);
  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'class') e.className = v;
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else if (v !== undefined && v !== null) e.setAttribute(k, v);
    }
    for (const kid of kids) e.append(kid instanceof Node ? kid : document.createTextNode(String(kid)));
    return e;
  };
  const status = (text) => { $('#status').textContent = text; };
  // Text from the server (file names, messages) for Leaflet, which takes a string as HTML:
  // an element whose text it is, so that a name like "<b>x.las" shows as written.
  const asText = (text) => el('span', {}, text);

  async function api(path, opts = {}) {
    const headers = Object.assign({ Authorization: 'Bearer ' + token }, opts.headers || {});
    if (opts.body !== undefined && typeof opts.body !== 'string') {
      opts.body = JSON.stringify(opts.body);
      headers['Content-Type'] = 'application/json';
    }
    const r = await fetch(path, Object.assign({}, opts, { headers }));
    if (opts.raw) return r;
    const data = await r.json().catch(() => ({ error: 'bad response' }));
    if (!r.ok) throw new Error(data.error || ('HTTP ' + r.status));
    return data;
  }

  /* ---- map ---- */
  const map = L.map('map', { zoomControl: true, preferCanvas: false }).setView([50, 0], 3);
  const BG = {
    osm: () => L.tileLayer('https://tile.openstreetmap.org/{z}/{x}/{y}.png',
      { maxZoom: 19, attribution: '&copy; OpenStreetMap contributors' }),
    topo: () => L.tileLayer('https://{s}.tile.opentopomap.org/{z}/{x}/{y}.png',
      { maxZoom: 17, attribution: 'Map data &copy; OpenStreetMap contributors, SRTM | Style &copy; OpenTopoMap (CC-BY-SA)' }),
  };
  let bgLayer = null;
  function setBackground(kind, url) {
    if (bgLayer) { map.removeLayer(bgLayer); bgLayer = null; }
    if (kind === 'custom' && url) bgLayer = L.tileLayer(url, { maxZoom: 22 });
    else if (BG[kind]) bgLayer = BG[kind]();
    if (bgLayer) bgLayer.addTo(map).bringToBack();
    $('#map').classList.toggle('plain', !bgLayer);
    state.background = bgLayer ? kind : 'plain';
    localStorage.setItem('isohyp-bg', kind);
    if (kind === 'custom') localStorage.setItem('isohyp-bg-url', url || '');
    for (const r of document.querySelectorAll('input[name=bg]')) r.checked = r.value === kind;
  }
  for (const r of document.querySelectorAll('input[name=bg]'))
    r.addEventListener('change', () => setBackground(r.value, $('#bg-url').value.trim()));
  $('#bg-url').addEventListener('change', () => {
    if ($('input[name=bg][value=custom]').checked) setBackground('custom', $('#bg-url').value.trim());
  });
  $('#bg-url').value = localStorage.getItem('isohyp-bg-url') || '';
  setBackground(params.get('bg') || localStorage.getItem('isohyp-bg') || 'osm', $('#bg-url').value);

  const scoreBox = L.control({ position: 'topleft' });
  scoreBox.onAdd = () => {
    const d = L.DomUtil.create('div', 'score-box');
    d.id = 'score';
    d.textContent = 'Score: –';
    L.DomEvent.disableClickPropagation(d);
    return d;
  };
  scoreBox.addTo(map);

  const fileLayers = L.layerGroup().addTo(map);
  const fileDots = L.layerGroup();
  const dotsForZoom = () => { if (map.getZoom() < 12) fileDots.addTo(map); else fileDots.remove(); };
  map.on('zoomend', dotsForZoom);
  const tileLayers = L.layerGroup().addTo(map);
  const areaLayers = L.layerGroup().addTo(map);
  const previewLayers = L.layerGroup().addTo(map);

  /* The preview's layers, each in a pane of its own so that a toggle keeps the drawing
   * order: the hillshade, the areas (vegetation, water, buildings, vector data) under the
   * contours (the overlay pane, 400), the rock and the north lines over them. */
  const LAYERS = ['vegetation', 'water', 'buildings', 'vector', 'cliffs', 'boulders', 'north-lines'];
  const LAYER_LABEL = { vegetation: 'Vegetation', water: 'Water', buildings: 'Buildings', vector: 'Vector data',
    cliffs: 'Cliffs', boulders: 'Boulders', 'north-lines': 'North lines', hillshade: 'Hillshade', contours: 'Contours' };
  const PANE_Z = { hillshade: 390, vegetation: 391, water: 392, buildings: 393, vector: 394, cliffs: 410, boulders: 411, 'north-lines': 412 };
  for (const [name, z] of Object.entries(PANE_Z)) map.createPane('ih-' + name).style.zIndex = String(z);
  const layerControl = L.control.layers(null, {}, { collapsed: false, position: 'topright' }).addTo(map);
  const layerOn = {}; // the user's toggles, kept from one preview to the next
  const shownLayers = {}; // name -> the Leaflet layer of the last result
  map.on('overlayadd', (e) => { for (const [k, l] of Object.entries(shownLayers)) if (l === e.layer) layerOn[k] = true; });
  map.on('overlayremove', (e) => { for (const [k, l] of Object.entries(shownLayers)) if (l === e.layer) layerOn[k] = false; });
  /* Leaflet path options of an ISOM code from the map picture's table (/api/styles): the
   * area's fill (or its pattern's ink), the line's ink and width (mm of paper, drawn about
   * 6 px a mm), a point's ink and size. */
  const MM = 6;
  /* The area patterns of the table (ISOM 2017-2 407/409 undergrowth stripes, 402/404 dots
   * in open land), as SVG patterns in ground size: the part's spacing, width and size are
   * mm of paper, 15 m on the ground a mm at 1:15000 and at 1:10000 (whose symbols are 150 %:
   * the factor of /api/styles "scales"), drawn at the zoom's metres per pixel (Web Mercator
   * at the map's latitude); turned from magnetic north by the part's turn_deg (stripes
   * along it, the dot grid 45 deg), both from src/map/isom_style.c as
   * src/pipeline/map_render.c draws them (the page's up is true north: turned by the
   * declination the map run used). */
  const SVGNS = 'http://www.w3.org/2000/svg';
  const patternDefs = (() => {
    const svg = document.createElementNS(SVGNS, 'svg');
    svg.setAttribute('id', 'isom-patterns');
    svg.setAttribute('width', '0');
    svg.setAttribute('height', '0');
    svg.setAttribute('aria-hidden', 'true');
    svg.style.position = 'absolute';
    const defs = document.createElementNS(SVGNS, 'defs');
    svg.append(defs);
    document.body.append(svg);
    return defs;
  })();
  const patternView = { declination: 0, scale: 15000 };
  const patternOf = (parts) => parts.find((q) => q.kind === 'stripes' || q.kind === 'dots');
  function groundPerMm() { return patternView.scale / 1000 * (state.symbolFactor[Number(patternView.scale)] || 1); }
  function metresPerPixel() {
    const lat = map.getCenter().lat * Math.PI / 180;
    return 40075016.686 * Math.cos(lat) / Math.pow(2, map.getZoom() + 8);
  }
  function svgEl(tag, attrs) {
    const e = document.createElementNS(SVGNS, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
    return e;
  }
  function updatePatterns() {
    const px = groundPerMm() / metresPerPixel(); // pixels a mm of the symbols
    patternDefs.replaceChildren();
    for (const [code, st] of Object.entries(state.styles)) {
      const pat = patternOf(st.parts);
      if (!pat) continue;
      const fill = st.parts.find((q) => q.kind === 'fill');
      const sp = pat.spacing * px;
      const turn = patternView.declination + (pat.turn_deg || 0);
      const p = svgEl('pattern', { id: 'isom-pat-' + code, patternUnits: 'userSpaceOnUse', width: sp, height: sp,
        patternTransform: 'rotate(' + turn + ')', 'data-spacing-px': sp, 'data-turn': turn });
      if (fill) p.append(svgEl('rect', { x: 0, y: 0, width: sp, height: sp, fill: fill.rgb }));
      if (pat.kind === 'stripes') { // a line along the pattern's up, pat.width wide
        const w = Math.max(1, pat.width * px);
        p.append(svgEl('rect', { x: 0, y: 0, width: w, height: sp, fill: pat.rgb }));
      } else {
        p.append(svgEl('circle', { cx: sp / 2, cy: sp / 2, r: Math.max(0.5, pat.size * px / 2), fill: pat.rgb }));
      }
      patternDefs.append(p);
    }
  }
  map.on('zoomend', updatePatterns);
  function isomStyle(code, point) {
    const st = state.styles[code] || state.styles[String(code).split('.')[0]];
    const parts = st ? st.parts : [];
    const pattern = patternOf(parts);
    const fill = parts.find((q) => q.kind === 'fill') || pattern;
    const line = parts.find((q) => q.kind === 'line');
    const dot = parts.find((q) => ['dot', 'ellipse', 'u', 'v'].includes(q.kind));
    if (point) {
      const q = dot || line || fill || { rgb: '#000000', size: 0.3 };
      return { radius: Math.max(2.5, (q.size || 0.3) * MM / 2), color: q.rgb, fillColor: q.rgb, fillOpacity: 1, weight: 1, className: 'isom-' + code };
    }
    return {
      color: line ? line.rgb : (fill ? fill.rgb : '#000000'),
      weight: line ? Math.max(0.8, line.width * MM) : 0,
      stroke: !!line,
      dashArray: line && line.dash > 0 ? (line.dash * MM) + ' ' + (line.gap * MM) : null,
      fill: !!fill, fillColor: pattern ? 'url(#isom-pat-' + st.code + ')' : (fill ? fill.rgb : undefined),
      fillOpacity: fill ? (fill.kind === 'fill' ? 0.6 : 1) : 0, // a pattern of lines alone: the paper between
      opacity: 1, className: 'isom-' + code,
    };
  }
  function addLayer(name, layer, count) {
    shownLayers[name] = layer;
    layerControl.addOverlay(layer, LAYER_LABEL[name] + (count !== undefined ? ' (' + count + ')' : ''));
    if (layerOn[name] !== false) layer.addTo(map);
  }
  function clearLayers() {
    for (const l of Object.values(shownLayers)) { layerControl.removeLayer(l); map.removeLayer(l); }
    for (const k of Object.keys(shownLayers)) delete shownLayers[k];
  }

  /* ---- steps ---- */
  function showStep(name) {
    for (const b of document.querySelectorAll('#steps button')) b.classList.toggle('active', b.dataset.step === name);
    for (const s of document.querySelectorAll('.step')) s.classList.toggle('active', s.id === 'step-' + name);
    state.step = name;
  }
  for (const b of document.querySelectorAll('#steps button')) b.addEventListener('click', () => showStep(b.dataset.step));

  /* ---- files ---- */
  const fmtSize = (n) => n >= 1 << 20 ? (n / (1 << 20)).toFixed(1) + ' MB' : (n / 1024).toFixed(0) + ' kB';
  function renderFiles() {
    const tb = $('#files tbody');
    tb.replaceChildren();
    fileLayers.clearLayers();
    fileDots.clearLayers();
    for (const f of state.files) {
      const crs = f.crs ? (f.crs.epsg ? 'EPSG:' + f.crs.epsg + ' ' : '') + f.crs.name : '';
      const crsCell = el('td', {});
      if (f.crs_missing) {
        const input = el('input', { type: 'number', min: '1', placeholder: 'EPSG', 'aria-label': 'EPSG code', class: 'epsg' });
        const btn = el('button', { class: 'set-crs' }, 'Set');
        const msg = el('div', { class: 'warn' });
        btn.addEventListener('click', async (ev) => {
          ev.stopPropagation();
          try {
            await api('/api/files/' + f.id + '/crs', { method: 'POST', body: { epsg: Number(input.value) } });
            await loadFiles();
          } catch (e) { msg.textContent = e.message; }
        });
        input.addEventListener('click', (ev) => ev.stopPropagation());
        crsCell.append(el('span', { class: 'badge' }, 'no CRS'), ' ', crs, el('div', { class: 'crs-set' }, input, ' ', btn), msg);
      } else {
        crsCell.append(crs);
      }
      if (f.boundary_note && !f.crs_missing) crsCell.append(el('div', { class: 'warn' }, f.boundary_note));
      for (const w of f.warnings) {
        const text = w.replace(/^[^:]*: /, '');
        if (!f.crs_missing) crsCell.append(el('div', { class: 'warn', title: text }, '⚠ ' + (text.length > 60 ? text.slice(0, 57) + '…' : text)));
      }
      const points = f.points === null ? (f.width + '×' + f.height + ' px') : f.points.toLocaleString('en-US');
      if (f.crs && f.crs.source === 'user') crsCell.append(el('div', { class: 'hint' }, 'set here'));
      const tr = el('tr', { class: 'file' + (state.file === f.id ? ' selected' : ''), 'data-id': f.id },
        el('td', { class: 'name' }, f.name, el('div', { class: 'hint' }, (f.kind === 'dem' ? 'DEM' : 'lidar') + ' · ' + fmtSize(f.size))),
        el('td', {}, points), crsCell);
      tr.addEventListener('click', () => chooseFile(f.id));
      tb.append(tr);
      if (f.boundary) {
        const layer = L.geoJSON(f.boundary, {
          style: { color: '#d32f2f', weight: 2, fill: true, fillOpacity: 0.04, className: 'file-boundary file-' + f.id },
        });
        layer.on('click', () => { if (!drawing) chooseFile(f.id); });
        layer.bindTooltip(asText(f.name));
        fileLayers.addLayer(layer);
        // far out, a file is a dot: a marker at its centre keeps it visible and clickable
        const dot = L.circleMarker(layer.getBounds().getCenter(), { radius: 5, color: '#d32f2f', weight: 2, fillOpacity: 0.6, className: 'file-dot' });
        dot.on('click', () => { if (!drawing) chooseFile(f.id); });
        dot.bindTooltip(asText(f.name));
        fileDots.addLayer(dot);
      }
    }
  }
  async function loadFiles() {
    const data = await api('/api/files');
    state.files = data.files;
    renderFiles();
    renderGenFiles();
    return data.files;
  }
  function fitFiles() {
    const b = L.latLngBounds([]);
    fileLayers.eachLayer((l) => b.extend(l.getBounds()));
    if (b.isValid()) map.fitBounds(b, { padding: [20, 20] });
    dotsForZoom();
  }

  /* ---- area: a tiny polygon-draw tool ---- */
  let drawing = null; // {points: [LatLng], line, markers}
  function renderArea() {
    areaLayers.clearLayers();
    if (state.area) {
      L.geoJSON(state.area, { interactive: false, style: { color: '#ff8c00', weight: 3, fillOpacity: 0.12, className: 'area-polygon' } }).addTo(areaLayers);
      const n = state.area.geometry.coordinates[0].length - 1;
      $('#area-info').textContent = 'Area: a polygon of ' + n + ' corners (saved in the output folder).';
    } else {
      $('#area-info').textContent = 'No area: the whole of the files is mapped.';
    }
  }
  function stopDrawing() {
    if (!drawing) return;
    areaLayers.removeLayer(drawing.group);
    drawing = null;
    map.getContainer().style.cursor = '';
    map.doubleClickZoom.enable();
    $('#area-finish').disabled = true;
  }
  $('#area-draw').addEventListener('click', () => {
    stopDrawing();
    drawing = { points: [], group: L.layerGroup().addTo(areaLayers) };
    drawing.line = L.polyline([], { color: '#ff8c00', dashArray: '4 4' }).addTo(drawing.group);
    map.getContainer().style.cursor = 'crosshair';
    map.doubleClickZoom.disable();
    $('#area-finish').disabled = false;
    status('Click the corners of the area on the map.');
  });
  map.on('click', (ev) => {
    if (!drawing) return;
    const pts = drawing.points;
    if (pts.length >= 3) { // closing on the first corner
      const p0 = map.latLngToContainerPoint(pts[0]), p = map.latLngToContainerPoint(ev.latlng);
      if (p0.distanceTo(p) < 8) { finishArea(); return; }
    }
    pts.push(ev.latlng);
    drawing.line.setLatLngs(pts);
    L.circleMarker(ev.latlng, { radius: 4, color: '#ff8c00' }).addTo(drawing.group);
  });
  async function finishArea() {
    if (!drawing) return;
    const pts = drawing.points;
    if (pts.length < 3) { status('An area needs at least 3 corners.'); return; }
    const ring = pts.map((p) => [p.lng, p.lat]);
    ring.push(ring[0]);
    const feature = { type: 'Feature', properties: {}, geometry: { type: 'Polygon', coordinates: [ring] } };
    stopDrawing();
    try {
      state.area = await api('/api/area', { method: 'PUT', body: feature });
      status('Area saved.');
    } catch (e) { status('Area: ' + e.message); }
    renderArea();
  }
  $('#area-finish').addEventListener('click', finishArea);
  $('#area-clear').addEventListener('click', async () => {
    stopDrawing();
    try { state.area = await api('/api/area', { method: 'PUT', body: 'null', headers: { 'Content-Type': 'application/json' } }); }
    catch (e) { status('Area: ' + e.message); }
    renderArea();
  });

  /* ---- test tile ---- */
  async function chooseFile(id) {
    state.file = id;
    state.tile = null;
    renderFiles();
    renderGenFiles();
    const f = state.files.find((x) => x.id === id);
    tileLayers.clearLayers();
    if (!f) return;
    if (!f.boundary) { $('#tile-info').textContent = f.name + ': set its CRS first.'; return; }
    try {
      state.tiles = await api('/api/files/' + id + '/tiles');
    } catch (e) { $('#tile-info').textContent = e.message; return; }
    L.geoJSON(state.tiles, {
      style: { color: '#555', weight: 1, fillOpacity: 0, className: 'tile' },
      onEachFeature: (feat, layer) => layer.on('click', (ev) => {
        if (drawing) return;
        L.DomEvent.stopPropagation(ev);
        chooseTile(feat.properties.i, feat.properties.j);
      }),
    }).addTo(tileLayers);
    $('#tile-info').textContent = f.name + ': ' + f.tiles.nx + ' × ' + f.tiles.ny + ' tiles. Click one.';
    if (f.tiles.nx * f.tiles.ny === 1) chooseTile(0, 0);
    if (state.step === 'files') showStep('tile');
  }
  function chooseTile(i, j) {
    state.tile = [i, j];
    tileLayers.eachLayer((g) => g.eachLayer((layer) => {
      const p = layer.feature.properties;
      const sel = p.i === i && p.j === j, near = Math.abs(p.i - i) <= 1 && Math.abs(p.j - j) <= 1;
      layer.setStyle(sel ? { color: '#1565c0', weight: 3, fillOpacity: 0.15 }
        : near ? { color: '#42a5f5', weight: 2, fillOpacity: 0.06 } : { color: '#555', weight: 1, fillOpacity: 0 });
    }));
    const f = state.files.find((x) => x.id === state.file);
    $('#tile-info').textContent = f.name + ': tile ' + i + ',' + j + ' and its neighbours.' +
      (f.preview ? '' : ' ' + (f.preview_note || ''));
    schedulePreview();
  }

  /* ---- parameters ---- */
  function optionValue(o) {
    const input = document.getElementById('opt-' + o.name);
    if (o.type === 'boolean') return input.checked;
    if (o.type === 'choice') return input.value;
    if (o.none && input.value === '') return o.none; // an empty limit: none (no limit)
    if (o.auto && (input.value.trim() === '' || input.value.trim() === o.auto)) return o.auto; // res: auto
    return Number(input.value);
  }
  const GROUP_LABEL = { contours: 'Contours', map: 'Map and DEM', vegetation: 'Vegetation', water: 'Water',
    buildings: 'Buildings', vector: 'Vector data', cliffs: 'Cliffs', boulders: 'Boulders', 'north-lines': 'North lines' };
  function renderParams() {
    const form = $('#params');
    form.replaceChildren();
    const groups = {}; // each option in the fieldset of its stage or layer (GET /api/options "group")
    for (const o of state.options) {
      const g = o.group || 'contours';
      if (!groups[g]) {
        groups[g] = el('fieldset', { class: 'group', 'data-group': g }, el('legend', {}, GROUP_LABEL[g] || g));
        form.append(groups[g]);
      }
      let input;
      if (o.type === 'boolean') {
        input = el('input', { type: 'checkbox', id: 'opt-' + o.name, name: o.name });
        input.checked = !!o.default;
      } else if (o.type === 'choice') {
        input = el('select', { id: 'opt-' + o.name, name: o.name }, ...o.choices.map((c) => el('option', { value: c }, c)));
        input.value = o.default;
      } else {
        const step = o.type === 'integer' ? 1 : 'any';
        input = o.auto // a number or the word for "from the data" (res: auto)
          ? el('input', { type: 'text', id: 'opt-' + o.name, name: o.name, placeholder: o.auto, inputmode: 'decimal' })
          : el('input', Object.assign({ type: 'number', id: 'opt-' + o.name, name: o.name, min: o.min, max: o.max, step: step },
            o.none ? { placeholder: o.none } : {})); // an empty limit: none
        input.value = o.default;
      }
      input.addEventListener('change', onParamsChanged);
      groups[o.group || 'contours'].append(el('div', { class: 'row', title: o.help },
        el('label', { for: 'opt-' + o.name }, o.label), input, el('span', { class: 'unit' }, o.unit)));
    }
  }
  let commandTimer = null;
  function currentOptions() {
    const v = {};
    for (const o of state.options) v[o.name] = optionValue(o);
    return v;
  }
  async function updateCommand() {
    try {
      const r = await api('/api/command', { method: 'POST', body: { options: currentOptions() } });
      $('#command').textContent = r.command;
      $('#command').classList.remove('warn');
    } catch (e) {
      $('#command').textContent = e.message;
      $('#command').classList.add('warn');
      $('#preview-stage').textContent = 'Parameters: ' + e.message;
      $('#preview-stage').classList.add('warn');
      status('Parameters: ' + e.message);
      document.body.dataset.params = 'error';
      return false;
    }
    document.body.dataset.params = 'ok';
    return true;
  }
  let lastOptions = '';
  function onParamsChanged() {
    const now = JSON.stringify(currentOptions());
    if (now === lastOptions) return; // a change event without a change (blur)
    lastOptions = now;
    clearTimeout(commandTimer);
    commandTimer = setTimeout(async () => { if (await updateCommand()) schedulePreview(); }, 150);
  }

  /* Server-Sent Events of a fetch response: onEvent(name, data) for each. */
  async function readEvents(resp, onEvent) {
    const reader = resp.body.getReader(), dec = new TextDecoder();
    let buf = '';
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buf += dec.decode(value, { stream: true });
      let k;
      while ((k = buf.indexOf('\n\n')) >= 0) {
        const block = buf.slice(0, k);
        buf = buf.slice(k + 2);
        let ev = 'message', data = '';
        for (const line of block.split('\n')) {
          if (line.startsWith('event: ')) ev = line.slice(7);
          else if (line.startsWith('data: ')) data += line.slice(6);
        }
        if (data) onEvent(ev, JSON.parse(data));
      }
    }
  }

  /* ---- preview ---- */
  let previewTimer = null;
  function schedulePreview() {
    clearTimeout(previewTimer);
    previewTimer = setTimeout(runPreview, 200);
  }
  function stat(dl, k, v) { dl.append(el('dt', {}, k), el('dd', {}, v)); }

  async function runPreview() {
    if (state.file === null || !state.tile) { $('#preview-stage').textContent = 'Choose a test tile first.'; return; }
    if (state.preview) state.preview.abort(); // the server also cancels the stale job
    const ctl = new AbortController();
    state.preview = ctl;
    const seq = ++state.previewCount;
    $('#preview-progress').value = 0;
    $('#preview-stage').textContent = 'starting';
    $('#preview-stage').classList.remove('warn');
    document.body.dataset.preview = 'running';
    let resp;
    try {
      resp = await api('/api/preview', {
        method: 'POST', raw: true, signal: ctl.signal,
        body: Object.assign({ file: state.file, tile: state.tile, options: currentOptions(), layers: $('#layers-on').checked },
          $('#compare-on').checked ? { compare: Object.assign(currentOptions(), { method: $('#compare-method').value }) } : {}),
      });
    } catch (e) { if (seq === state.previewCount) $('#preview-stage').textContent = e.message; return; }
    if (!resp.ok) {
      const d = await resp.json().catch(() => ({}));
      $('#preview-stage').textContent = d.error || 'HTTP ' + resp.status;
      $('#preview-stage').classList.add('warn');
      document.body.dataset.preview = 'error';
      return;
    }
    try {
      await readEvents(resp, (ev, d) => { if (seq === state.previewCount) onPreviewEvent(ev, d); });
    } catch (e) { if (e.name !== 'AbortError' && seq === state.previewCount) $('#preview-stage').textContent = e.message; }
  }

  const fmtNum = (v) => (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0)) ? v.toExponential(3) : v.toPrecision(4);
  /* The score corner: S_λ, mse, energy of the preview (and of the compared method). */
  function renderScore(d) {
    const box = $('#score');
    box.replaceChildren();
    if (!d.score) { box.textContent = 'Score: n/a (no data in the tiles)'; return; }
    const cols = [[d.method, d.score]];
    if (d.compare) cols.push([d.compare.method + ' (dashed)', d.compare.score]);
    const head = el('tr', {}, el('th', {}, ''), ...cols.map(([m]) => el('th', { class: 'method' }, m)));
    const row = (label, key) => el('tr', { class: 'score-' + key }, el('th', {}, label),
      ...cols.map(([, sc]) => el('td', { 'data-value': sc ? String(sc[key]) : '' }, sc ? fmtNum(sc[key]) : 'n/a')));
    box.append(el('table', {}, head, row('S_λ', 'S'), row('mse', 'mse'), row('λ·energy', 'lambda_energy')),
      el('div', { class: 'hint' }, 'λ = ' + d.score.lambda + ', mean of ' + d.score.tiles + ' tiles'));
    // honesty (score.h): the share of contour vertices whose level is off the ground by more than a quarter interval
    box.querySelector('table').append(el('tr', { class: 'score-off_quarter', title: 'share of contour vertices more than a quarter interval off the DEM under them' },
      el('th', {}, 'off > ¼ int.'), ...cols.map(([, sc]) => el('td', { 'data-value': sc ? String(sc.off_quarter) : '' },
        sc && sc.off_quarter !== undefined ? (100 * sc.off_quarter).toFixed(2) + ' %' : 'n/a'))));
    if ((d.method === 'optimize' || (d.compare && d.compare.method === 'optimize')) && d.stats && d.stats.optimize_limit_s > 0)
      box.append(el('div', { class: 'hint' }, 'preview: the optimizer stops after ' +
        d.stats.optimize_limit_s.toFixed(1) + ' s for the test area; the map runs its full budget'));
    renderTopLines(box, d);
    box.title = 'S_λ = mse + λ · energy (thesis eq. 3.1): mse of the Sibson re-interpolation of the contours against the DEM, energy of the contour lines';
  }

  /* The lines that weigh most in λ·energy (the preview's score.top_lines: level, length,
   * share), folded under "heaviest lines" so that the box stays small over the map;
   * clicking one highlights it on the map (and pans to it when it is out of view). */
  const highlightLayer = L.layerGroup(); // inside previewLayers: a new result clears it
  function renderTopLines(box, d) {
    highlightLayer.clearLayers();
    state.highlighted = null;
    const top = (d.score && d.score.top_lines) || [];
    if (!top.length) return;
    const list = el('ol', { class: 'top-lines' });
    for (const t of top) {
      const item = el('li', { 'data-feature': String(t.feature), title: 'F ' + fmtNum(t.F) + ', ' + t.vertices + ' vertices, tile ' + t.tile.join(',') },
        'level ' + t.level + ', ' + fmtNum(t.length) + ' m' + (t.closed ? ' ring' : '') + ': ' + (100 * t.share).toFixed(1) + ' % of λ·energy');
      item.addEventListener('click', () => highlightLine(t.feature, list, item));
      list.append(item);
    }
    box.append(el('details', { class: 'top-lines' }, el('summary', { class: 'hint' }, 'heaviest lines'), list));
  }
  function highlightLine(feature, list, item) {
    highlightLayer.clearLayers();
    for (const li of list.children) li.classList.toggle('selected', li === item);
    const f = state.lastResult && state.lastResult.contours.features[feature];
    if (!f) return;
    const line = L.geoJSON(f, { interactive: false, style: { color: '#e91e63', weight: 5, opacity: 0.9, className: 'contour-highlight' } });
    const b = line.getBounds();
    if (!previewLayers.hasLayer(highlightLayer)) previewLayers.addLayer(highlightLayer);
    highlightLayer.addLayer(line);
    highlightLayer.addLayer(L.circleMarker(b.getCenter(), { radius: 12, color: '#e91e63', weight: 2, fill: false, interactive: false, className: 'contour-highlight-ring' }));
    if (!map.getBounds().contains(b)) map.panTo(b.getCenter());
    state.highlighted = feature;
  }

  const BROWN = '#b5561a'; // ISOM 2017-2 contour brown (Mapper's "Brown 100%", approx.)
  function onPreviewEvent(ev, d) {
    if (ev === 'progress') {
      $('#preview-progress').value = d.total ? d.done / d.total : 0;
      $('#preview-stage').textContent = d.stage + ' ' + d.done + '/' + d.total;
    } else if (ev === 'error') {
      $('#preview-stage').textContent = d.message;
      $('#preview-stage').classList.add('warn');
      $('#score').textContent = 'Score: – (' + (d.code || 'error') + ')';
      document.body.dataset.preview = 'error';
    } else if (ev === 'cancelled') {
      $('#preview-stage').textContent = 'cancelled: ' + d.reason;
    } else if (ev === 'result') {
      showResult(d);
    }
  }
  function showResult(d) {
    state.lastResult = d;
    if (d.layers) {
      patternView.declination = d.layers_declination || 0;
      patternView.scale = Number(d.layers_scale) || 15000;
    }
    previewLayers.clearLayers();
    clearLayers();
    addLayer('hillshade', L.imageOverlay(d.hillshade.url, d.hillshade.bounds, { opacity: 0.85, className: 'hillshade', pane: 'ih-hillshade' }));
    if (d.basemap) L.geoJSON(d.basemap, { interactive: false, style: { color: '#8a6a50', weight: 0.6, opacity: 0.7 } }).addTo(previewLayers);
    if (d.compare) L.geoJSON(d.compare.contours, {
      interactive: false,
      style: () => ({ color: '#7b1fa2', weight: 1.2, opacity: 0.9, dashArray: '5 4', className: 'contour-compare' }),
    }).addTo(previewLayers);
    const contours = L.geoJSON(d.contours, {
      interactive: false,
      style: (f) => ({ color: BROWN, weight: f.properties.index ? 2.6 : 1.2, opacity: 1, className: f.properties.index ? 'contour index' : 'contour' }),
    });
    contours.addTo(previewLayers);
    addLayer('contours', previewLayers);
    for (const name of LAYERS) {
      const fc = d.layers && d.layers[name];
      if (!fc) continue;
      const pane = 'ih-' + name;
      addLayer(name, L.geoJSON(fc, {
        pane, interactive: false,
        style: (f) => isomStyle(f.properties.code, false),
        pointToLayer: (f, ll) => L.circleMarker(ll, Object.assign({ pane }, isomStyle(f.properties.code, true))),
      }), fc.features.length);
    }
    $('#preview-progress').value = 1;
    $('#preview-stage').textContent = 'done: ' + d.contours.features.length + ' contours' +
      (d.res_m ? ', DEM cells ' + d.res_m + ' m' + (d.res_auto ? ' (auto: ' + d.density.toPrecision(2) + ' ground points/m²)' : '') : '');
    const dl = $('#preview-stats');
    dl.replaceChildren();
    dl.dataset.features = String(d.stats.features);
    stat(dl, 'file', d.name);
    stat(dl, 'tiles', d.tiles.length + ' (around ' + d.tile.join(',') + ')');
    stat(dl, 'method', d.method + ', interval ' + d.interval + ' m');
    if (d.compare) stat(dl, 'compared', d.compare.method + ': ' + d.compare.features + ' contours');
    stat(dl, 'contours', d.stats.features + ' (' + d.stats.index_features + ' index)');
    stat(dl, 'vertices', d.stats.vertices.toLocaleString('en-US'));
    if (d.basemap) stat(dl, 'base map', d.stats.basemap_features + ' lines');
    if (d.layers) stat(dl, 'layers', LAYERS.map((k) => LAYER_LABEL[k].toLowerCase() + ' ' + d.layers[k].features.length).join(', ') +
      (d.layers_cached ? ' (unchanged options: reused)' : ''));
    if (d.layers_error) stat(dl, 'layers', 'not drawn: ' + d.layers_error);
    if (d.layers_note) stat(dl, 'note', d.layers_note);
    const ms = d.stats.ms;
    stat(dl, 'time', (ms.read + ms.tiles + ms.hillshade + (ms.layers || 0) + ms.geojson).toFixed(0) + ' ms on ' + d.stats.threads + ' threads' +
      (ms.layers ? ' (layers ' + ms.layers.toFixed(0) + ' ms)' : ''));
    for (const o of state.options) {
      const row = document.getElementById('opt-' + o.name).closest('.row');
      row.classList.toggle('pending', d.pending.includes(o.name));
      row.title = o.help + (d.pending.includes(o.name) ? ' (applied by Generate, not by the preview)' : '');
    }
    $('#preview-notes').textContent = d.pending.length ? 'Drawn by Generate, not by the preview: ' + d.pending.join(', ') + '.' : '';
    renderScore(d);
    document.body.dataset.preview = 'done';
    if (!state.previewFitted) { map.fitBounds(d.hillshade.bounds); state.previewFitted = true; }
    updatePatterns();
  }
  $('#preview-run').addEventListener('click', runPreview);
  $('#compare-on').addEventListener('change', schedulePreview);
  $('#compare-method').addEventListener('change', () => { if ($('#compare-on').checked) schedulePreview(); });

  /* ---- generate ---- */
  function renderGenFiles() {
    const box = $('#gen-files');
    const was = new Set([...box.querySelectorAll('input:checked')].map((i) => Number(i.value)));
    const first = box.childElementCount === 0;
    box.replaceChildren();
    for (const f of state.files) {
      const ok = !!f.boundary;
      const input = el('input', { type: 'checkbox', value: f.id, class: 'gen-file' });
      input.checked = ok && (first ? f.id === state.file : was.has(f.id) || f.id === state.file);
      input.disabled = !ok;
      box.append(el('label', { title: ok ? f.name : f.name + ': set its CRS first' }, input, ' ', f.name, ok ? '' : ' (no CRS)'));
    }
  }
  const fmtTime = (s) => s < 60 ? Math.round(s) + ' s' : Math.floor(s / 60) + ' min ' + Math.round(s % 60) + ' s';
  function genStage(text, bad) {
    $('#gen-stage').textContent = text;
    $('#gen-stage').classList.toggle('warn', !!bad);
  }
  async function runGenerate() {
    const files = [...document.querySelectorAll('#gen-files input:checked')].map((i) => Number(i.value));
    if (!files.length) { genStage('Tick the files to map.', true); return; }
    const body = {
      name: $('#gen-name').value.trim(), files, options: currentOptions(), area: state.area || null,
      outputs: { png: $('#gen-png').checked, geojson: $('#gen-geojson').checked, dem: $('#gen-dem').checked },
      overwrite: $('#gen-overwrite').checked,
    };
    $('#gen-written').replaceChildren();
    $('#gen-command').textContent = '';
    $('#gen-progress').value = 0;
    genStage('starting');
    document.body.dataset.generate = 'running';
    $('#generate').disabled = true;
    let resp;
    try {
      resp = await api('/api/generate', { method: 'POST', raw: true, body });
    } catch (e) { genStage(e.message, true); document.body.dataset.generate = 'error'; $('#generate').disabled = false; return; }
    if (!resp.ok) {
      const d = await resp.json().catch(() => ({}));
      genStage(d.error || 'HTTP ' + resp.status, true);
      document.body.dataset.generate = 'error';
      $('#generate').disabled = false;
      return;
    }
    $('#gen-cancel').disabled = false;
    let final = null;
    try {
      await readEvents(resp, (ev, d) => {
        if (ev === 'progress') {
          $('#gen-progress').value = d.done / d.total;
          const left = d.eta_s === null || d.eta_s === undefined ? '' : ', about ' + fmtTime(d.eta_s) + ' left';
          genStage(d.stage + ' ' + Math.round(d.done / 10) + ' %' + left);
        } else if (ev === 'result') {
          final = 'done';
          $('#gen-progress').value = 1;
          genStage('Written in ' + d.seconds + ' s: ' + d.contours + ' contours, ' + d.knolls + ' knolls, ' + d.depressions + ' depressions (EPSG:' + d.epsg + ', 1:' + d.scale + ').');
          for (const f of d.files) $('#gen-written').append(el('li', { class: 'written' }, f.path + ' (' + fmtSize(f.bytes) + ')'));
          $('#gen-command').textContent = d.command || '';
          state.generated = d;
        } else if (ev === 'error') {
          final = 'error';
          genStage(d.message, true);
        } else if (ev === 'cancelled') {
          final = 'cancelled';
          genStage('Cancelled (' + d.reason + '): nothing was written.', true);
        }
      });
    } catch (e) { final = 'error'; genStage(e.message, true); }
    document.body.dataset.generate = final || 'error';
    $('#gen-cancel').disabled = true;
    $('#generate').disabled = !state.generate;
  }
  $('#generate').addEventListener('click', runGenerate);
  $('#gen-cancel').addEventListener('click', async () => {
    try { await api('/api/generate/cancel', { method: 'POST', body: {} }); } catch (e) { genStage(e.message, true); }
  });

  /* ---- start ---- */
  async function start() {
    if (!token) { status('No access token: open the address isohyp serve printed.'); return; }
    try {
      const [, opts, area, st, styles] = await Promise.all([loadFiles(), api('/api/options'), api('/api/area'), api('/api/status'), api('/api/styles')]);
      state.styles = {};
      for (const st1 of styles.styles) state.styles[st1.code] = st1;
      for (const s1 of styles.scales || []) state.symbolFactor[s1.scale] = s1.factor;
      // file options (vector) are the server's own: isohyp serve --vector FILE, not a form field
      state.options = opts.options.filter((o) => o.type !== 'files' && o.type !== 'names');
      renderParams();
      lastOptions = JSON.stringify(currentOptions());
      await updateCommand();
      state.area = area;
      renderArea();
      state.generate = st.generate;
      $('#generate').disabled = !st.generate;
      $('#generate-note').textContent = st.generate ? '' : st.generate_note;
      fitFiles();
      status(state.files.length + ' file' + (state.files.length === 1 ? '' : 's'));
      document.body.dataset.ready = '1';
    } catch (e) { status('Error: ' + e.message); }
  }
  $('#layers-on').addEventListener('change', schedulePreview);
  window.isohyp = { map, state, chooseFile, chooseTile, runPreview, runGenerate, showStep, fileLayers, tileLayers, areaLayers, previewLayers, layerControl, shownLayers, isomStyle, updatePatterns, patternView };
  start();
})();
