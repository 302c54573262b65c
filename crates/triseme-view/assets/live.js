// The triseme live page's player (inlined by `triseme_view::live_page_html` after the three.js
// bundle). It reads the rig `.glb` (the mean face with the face basis as morph targets) from the
// page's own base64 data block, opens `EventSource('/events')` on the server that sent the page
// (`triseme live --serve`; the page's CSP allows `connect-src 'self'` and nothing else) and sets
// the mesh's morph-target influences from each event's `{"t":T,"weights":[...]}`. An
// `event: end` means the input ended: the page closes the stream (no reconnect) and holds the
// last frame.
//
// The scene (camera, lights, skin, flat shading, drag/wheel/double-click) is viewer.js's, copied
// rather than shared so that the offline page stays byte for byte what it was.
//
// For tests and scripts, on `<body>`: `data-ready` (1 once the face is drawn), `data-state`
// (connecting, live, ended, error), `data-frames` (events applied), `data-changes` (events whose
// influences differ from the previous frame's), `data-time` (the latest frame's t, 3 decimals),
// `data-influence` (the sum of |influence| read back from the mesh after the latest event, 6
// decimals) and `data-error`; `window.trisemeLive` has the same and the latest weights.
(() => {
  'use strict';

  const BACKGROUND = 0xdcdcdc;
  const SKIN = 0xc98f76;
  const FOV = 28;
  const YAW = 18;
  const PITCH = 6;
  const MARGIN = 1.05;

  const body = document.body;
  const $ = (id) => document.getElementById(id);
  const message = $('message');
  const statusLabel = $('status');
  const clockLabel = $('clock');

  const live = { ready: false, state: 'connecting', frames: 0, changes: 0, time: 0, weights: null, error: null };
  window.trisemeLive = live;
  body.dataset.ready = '0';
  body.dataset.frames = '0';
  body.dataset.changes = '0';

  function setState(state, text) {
    live.state = state;
    body.dataset.state = state;
    statusLabel.textContent = text;
  }
  setState('connecting', 'connecting');

  function fail(text) {
    live.error = text;
    body.dataset.error = text;
    message.textContent = text;
    message.hidden = false;
    setState('error', 'error');
    console.error('triseme live viewer: ' + text);
  }

  function decodeBlock(id) {
    const text = $(id).textContent.replace(/\s+/g, '');
    const binary = atob(text);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return bytes;
  }

  // ---- three.js scene (as viewer.js) ------------------------------------------------------------
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: $('view'), antialias: true });
  } catch (e) {
    fail('this browser cannot draw WebGL: ' + e.message);
    return;
  }
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  const camera = new THREE.PerspectiveCamera(FOV, 1, 0.001, 1000);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x6b6b6b, 1.8));
  const keyLight = new THREE.DirectionalLight(0xffffff, 2.4);
  const fillLight = new THREE.DirectionalLight(0xffffff, 0.6);
  scene.add(keyLight, fillLight);

  const view = { yaw: YAW, pitch: PITCH, zoom: 1 };
  const center = new THREE.Vector3();
  const size = new THREE.Vector3(1, 1, 1);
  let mesh = null;

  function resize() {
    const canvas = renderer.domElement;
    const width = canvas.clientWidth || 1;
    const height = canvas.clientHeight || 1;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    frame();
  }

  function frame() {
    const vfov = (FOV * Math.PI) / 180;
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect);
    const yaw = (view.yaw * Math.PI) / 180;
    const pitch = (view.pitch * Math.PI) / 180;
    const dir = new THREE.Vector3(
      Math.sin(yaw) * Math.cos(pitch),
      Math.sin(pitch),
      Math.cos(yaw) * Math.cos(pitch),
    );
    const across = 0.5 * (size.x * Math.cos(yaw) + size.z * Math.sin(yaw));
    const up = 0.5 * (size.y * Math.cos(pitch) + size.z * Math.sin(pitch));
    const depth = 0.5 * (size.z * Math.cos(yaw) + size.x * Math.sin(yaw));
    const distance =
      (MARGIN * Math.max(up / Math.tan(vfov / 2), across / Math.tan(hfov / 2))) / view.zoom + depth;
    camera.position.copy(center).addScaledVector(dir, distance);
    camera.near = distance / 100;
    camera.far = distance * 100;
    camera.lookAt(center);
    camera.updateProjectionMatrix();
    keyLight.position.copy(center).add(new THREE.Vector3(-0.6, 1.0, 1.2).multiplyScalar(distance));
    keyLight.target.position.copy(center);
    keyLight.target.updateMatrixWorld();
    fillLight.position.copy(center).add(new THREE.Vector3(1.0, -0.2, 0.8).multiplyScalar(distance));
    fillLight.target.position.copy(center);
    fillLight.target.updateMatrixWorld();
  }

  function draw() {
    renderer.render(scene, camera);
    if (!live.ready) {
      live.ready = true;
      body.dataset.ready = '1';
    }
    window.requestAnimationFrame(draw);
  }

  window.addEventListener('resize', resize);
  const canvas = renderer.domElement;
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, yaw: view.yaw, pitch: view.pitch };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    view.yaw = drag.yaw - (e.clientX - drag.x) * 0.4;
    view.pitch = Math.min(80, Math.max(-80, drag.pitch + (e.clientY - drag.y) * 0.4));
    frame();
  });
  canvas.addEventListener('pointerup', () => {
    drag = null;
  });
  canvas.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      view.zoom = Math.min(8, Math.max(0.5, view.zoom * Math.exp(-e.deltaY * 0.001)));
      frame();
    },
    { passive: false },
  );
  canvas.addEventListener('dblclick', () => {
    Object.assign(view, { yaw: YAW, pitch: PITCH, zoom: 1 });
    frame();
  });

  // ---- the stream ------------------------------------------------------------------------------
  function apply(frameData) {
    const influences = mesh.morphTargetInfluences;
    const w = frameData.weights;
    if (!Array.isArray(w) || w.length !== influences.length || !Number.isFinite(frameData.t)) {
      throw new Error(
        'expected {"t":T,"weights":[' + influences.length + ' numbers]}, got ' +
          (Array.isArray(w) ? w.length + ' weights' : typeof w),
      );
    }
    let changed = false;
    let sum = 0;
    for (let i = 0; i < w.length; i++) {
      const v = Number(w[i]);
      if (influences[i] !== v) changed = true;
      influences[i] = v;
      sum += Math.abs(influences[i]);
    }
    live.frames += 1;
    if (changed && live.frames > 1) live.changes += 1;
    live.time = frameData.t;
    live.weights = w;
    body.dataset.frames = String(live.frames);
    body.dataset.changes = String(live.changes);
    body.dataset.time = frameData.t.toFixed(3);
    body.dataset.influence = sum.toFixed(6);
    clockLabel.textContent = frameData.t.toFixed(2) + ' s, ' + live.frames + ' frames';
  }

  function connect() {
    const events = new EventSource('/events');
    events.addEventListener('open', () => {
      if (live.state === 'connecting') setState('live', 'live');
    });
    events.addEventListener('message', (e) => {
      if (live.state === 'error') return;
      try {
        apply(JSON.parse(e.data));
      } catch (err) {
        events.close();
        fail('a frame from the server cannot be shown: ' + err.message);
      }
    });
    events.addEventListener('end', () => {
      events.close();
      if (live.state !== 'error') setState('ended', 'ended');
    });
    events.addEventListener('error', () => {
      // The browser reconnects on its own while the server runs; say so meanwhile.
      if (live.state === 'live' || live.state === 'connecting') setState('connecting', 'reconnecting');
      if (events.readyState === EventSource.CLOSED && live.state !== 'ended') {
        fail('the live stream closed (is `triseme live --serve` still running?)');
      }
    });
  }

  function onLoad(gltf) {
    const root = gltf.scene;
    root.traverse((node) => {
      if (node.isMesh) {
        node.material = new THREE.MeshStandardMaterial({
          color: SKIN,
          roughness: 0.7,
          metalness: 0,
          flatShading: true,
          side: THREE.DoubleSide,
        });
        node.material.onBeforeCompile = (shader) => {
          shader.fragmentShader = shader.fragmentShader.replace(
            '#include <color_fragment>',
            '#include <color_fragment>\n\tif (!gl_FrontFacing) diffuseColor.rgb *= vec3(0.45, 0.16, 0.16);',
          );
        };
        node.frustumCulled = false;
        if (!mesh && node.morphTargetInfluences) mesh = node;
      }
    });
    if (!mesh) {
      fail('the face mesh has no morph targets');
      return;
    }
    scene.add(root);
    const box = new THREE.Box3().setFromObject(root);
    box.getCenter(center);
    box.getSize(size);
    size.max(new THREE.Vector3(1e-6, 1e-6, 1e-6));
    resize();
    window.requestAnimationFrame(draw);
    connect();
  }

  let glb;
  try {
    glb = decodeBlock('triseme-glb');
  } catch (e) {
    fail('the embedded face is not base64: ' + e.message);
    return;
  }
  new THREE.GLTFLoader().parse(glb.buffer, '', onLoad, (e) =>
    fail('cannot read the embedded .glb: ' + (e && e.message ? e.message : String(e))),
  );
})();
