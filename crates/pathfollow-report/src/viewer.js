// report.html's 3D playback: the path, the output's trace up to the current time, the arm
// as a stick figure and the mobile base, with play, pause, speed and a time slider.
// Needs the global THREE (the bundle of ../assets/three.bundle.min.js) and the JSON in
// <script id="run-data">. Exposes window.__report for the headless-browser test.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('run-data').textContent);
  const view = document.getElementById('viewer');
  const slider = document.getElementById('slider');
  const playBtn = document.getElementById('play');
  const speedSel = document.getElementById('speed');
  const tLabel = document.getElementById('time');
  const n = D.t.length;
  const report = { ready: false, frames: n, frame: 0, playing: false };
  window.__report = report;
  if (n === 0) {
    view.textContent = 'No frames to play.';
    report.ready = true;
    return;
  }

  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    view.textContent = 'The 3D view needs WebGL, which this browser does not provide (' + e.message + ').';
    console.error('WebGL unavailable: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const size0 = () => [Math.max(view.clientWidth, 200), Math.max(view.clientHeight, 200)];
  let [W, H] = size0();
  renderer.setSize(W, H);
  view.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);

  // Bounds of everything drawn.
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const grow = (x, y, z) => {
    const p = [x, y, z];
    for (let a = 0; a < 3; a++) {
      if (Number.isFinite(p[a])) {
        lo[a] = Math.min(lo[a], p[a]);
        hi[a] = Math.max(hi[a], p[a]);
      }
    }
  };
  const growFlat = (f) => {
    for (let i = 0; i + 2 < f.length; i += 3) grow(f[i], f[i + 1], f[i + 2]);
  };
  growFlat(D.path);
  growFlat(D.trace);
  growFlat(D.arm);
  const reach = D.footprint.reduce((r, p) => Math.max(r, Math.hypot(p[0], p[1])), 0);
  if (D.base) {
    for (let i = 0; i + 2 < D.base.length; i += 3) {
      grow(D.base[i] - reach, D.base[i + 1] - reach, 0);
      grow(D.base[i] + reach, D.base[i + 1] + reach, 0);
    }
  }
  for (let a = 0; a < 3; a++) {
    if (!(hi[a] >= lo[a])) {
      lo[a] = -1;
      hi[a] = 1;
    }
  }
  const c = [0, 1, 2].map((a) => 0.5 * (lo[a] + hi[a]));
  const size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-3);

  const camera = new THREE.PerspectiveCamera(40, W / H, size / 1000, size * 100);
  camera.up.set(0, 0, 1);
  camera.position.set(c[0] + 0.95 * size, c[1] - 1.15 * size, c[2] + 0.7 * size);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.set(c[0], c[1], c[2]);
  controls.update();

  // Floor grid (z = min(0, lowest point)) and world axes at the origin.
  const floor = Math.min(0, lo[2]);
  const gridSize = 1.4 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-3);
  const grid = new THREE.GridHelper(gridSize, 14, 0xc8c8c8, 0xe4e4e4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(c[0], c[1], floor);
  scene.add(grid);
  const axes = new THREE.AxesHelper(0.25 * size);
  axes.position.set(0, 0, floor);
  scene.add(axes);

  const geometry = (flat) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(flat), 3));
    return g;
  };
  // Colours match the figures: path dark grey, trace blue, arm grey, base green.
  const path = new (D.closed ? THREE.LineLoop : THREE.Line)(
    geometry(D.path),
    new THREE.LineBasicMaterial({ color: 0x282828 })
  );
  scene.add(path);
  const trace = new THREE.Line(geometry(D.trace), new THREE.LineBasicMaterial({ color: 0x1f77b4 }));
  trace.frustumCulled = false;
  scene.add(trace);
  const tool = new THREE.Points(
    geometry([0, 0, 0]),
    new THREE.PointsMaterial({ color: 0x1f77b4, size: 9, sizeAttenuation: false })
  );
  tool.frustumCulled = false;
  scene.add(tool);

  // A pose output: the tool's x- (red) and z-axis (navy) at the tool point.
  let toolAxes = null;
  const axisLength = 0.06 * size;
  if (D.tool_axes) {
    toolAxes = new THREE.Group();
    for (const color of [0xd62728, 0x141478]) {
      const line = new THREE.Line(geometry(new Array(6).fill(0)), new THREE.LineBasicMaterial({ color }));
      line.frustumCulled = false;
      toolAxes.add(line);
    }
    scene.add(toolAxes);
  }

  const npts = D.npts;
  let arm = null;
  let joints = null;
  if (npts > 0) {
    arm = new THREE.Line(geometry(new Array(3 * npts).fill(0)), new THREE.LineBasicMaterial({ color: 0x555555 }));
    arm.frustumCulled = false;
    scene.add(arm);
    joints = new THREE.Points(
      geometry(new Array(3 * npts).fill(0)),
      new THREE.PointsMaterial({ color: 0xff7f0e, size: 7, sizeAttenuation: false })
    );
    joints.frustumCulled = false;
    scene.add(joints);
  }
  let base = null;
  if (D.base && D.footprint.length > 1) {
    base = new THREE.Group();
    const fp = [];
    for (const p of D.footprint) fp.push(p[0], p[1], 0);
    base.add(new THREE.LineLoop(geometry(fp), new THREE.LineBasicMaterial({ color: 0x2ca02c })));
    base.add(new THREE.Line(geometry([0, 0, 0, reach, 0, 0]), new THREE.LineBasicMaterial({ color: 0x2ca02c })));
    base.position.z = floor;
    scene.add(base);
  }

  function render() {
    renderer.render(scene, camera);
  }
  controls.addEventListener('change', render);

  function setFrame(k) {
    k = Math.max(0, Math.min(n - 1, Math.round(k)));
    report.frame = k;
    trace.geometry.setDrawRange(0, k + 1);
    const tp = tool.geometry.attributes.position;
    tp.setXYZ(0, D.trace[3 * k], D.trace[3 * k + 1], D.trace[3 * k + 2]);
    tp.needsUpdate = true;
    if (arm) {
      for (const obj of [arm, joints]) {
        const a = obj.geometry.attributes.position;
        for (let i = 0; i < npts; i++) {
          const o = 3 * (k * npts + i);
          a.setXYZ(i, D.arm[o], D.arm[o + 1], D.arm[o + 2]);
        }
        a.needsUpdate = true;
      }
    }
    if (toolAxes) {
      const p = [D.trace[3 * k], D.trace[3 * k + 1], D.trace[3 * k + 2]];
      toolAxes.children.forEach((line, j) => {
        const a = line.geometry.attributes.position;
        const o = 6 * k + 3 * j;
        a.setXYZ(0, p[0], p[1], p[2]);
        a.setXYZ(1, p[0] + axisLength * D.tool_axes[o], p[1] + axisLength * D.tool_axes[o + 1],
          p[2] + axisLength * D.tool_axes[o + 2]);
        a.needsUpdate = true;
      });
    }
    if (base) {
      base.position.x = D.base[3 * k];
      base.position.y = D.base[3 * k + 1];
      base.rotation.z = D.base[3 * k + 2];
    }
    slider.value = String(k);
    tLabel.textContent = 't = ' + D.t[k].toFixed(2) + ' s';
    render();
  }

  // Playback in simulated time: the frame whose time is the latest not after the clock.
  let clock = D.t[0];
  let last = null;
  function frameAt(t) {
    let a = 0;
    let b = n - 1;
    while (a < b) {
      const m = (a + b + 1) >> 1;
      if (D.t[m] <= t) a = m;
      else b = m - 1;
    }
    return a;
  }
  function tick(now) {
    if (!report.playing) return;
    if (last !== null) clock += ((now - last) / 1000) * Number(speedSel.value);
    last = now;
    if (clock >= D.t[n - 1]) {
      setFrame(n - 1);
      pause();
      return;
    }
    setFrame(frameAt(clock));
    requestAnimationFrame(tick);
  }
  function play() {
    if (report.frame >= n - 1) report.frame = 0;
    clock = D.t[report.frame];
    last = null;
    report.playing = true;
    playBtn.textContent = 'Pause';
    requestAnimationFrame(tick);
  }
  function pause() {
    report.playing = false;
    playBtn.textContent = 'Play';
  }
  playBtn.addEventListener('click', () => (report.playing ? pause() : play()));
  slider.min = '0';
  slider.max = String(n - 1);
  slider.addEventListener('input', () => {
    pause();
    setFrame(Number(slider.value));
  });
  window.addEventListener('resize', () => {
    [W, H] = size0();
    camera.aspect = W / H;
    camera.updateProjectionMatrix();
    renderer.setSize(W, H);
    render();
  });

  setFrame(n - 1);
  Object.assign(report, { ready: true, setFrame, play, pause, render, renderer, objects: { path, trace, arm, base, axes: toolAxes } });
})();
