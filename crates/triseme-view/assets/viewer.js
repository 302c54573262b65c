// The triseme viewer page's player (inlined by `triseme_view::page_html` after the three.js
// bundle, which defines the global `THREE`). It reads the `.glb` (and the WAV, if any) from the
// page's own base64 data blocks, so it fetches nothing.
//
// Clock: with audio, `audio.currentTime` drives the animation; without it, `performance.now()`.
// Query parameter `?t=SECONDS` seeks there and holds (paused), for deterministic screenshots.
// For tests and scripts: `window.trisemeReady` (true once the first frame at the requested time
// is drawn), `window.trisemeTime` (the time of the last drawn frame, seconds), `window.trisemeError`
// (a message when the page cannot play), `window.triseme` ({ play, pause, seek, duration, ... }),
// and the same facts on `<body>` as `data-ready`, `data-time`, `data-duration`, `data-playing`,
// `data-error`. With Rhubarb mouth cues (a `triseme-cues` JSON block), a panel beside the face
// shows the mouth shape of the cue at the drawn time, and `<body>` carries it as `data-shape`.
(() => {
  'use strict';

  const BACKGROUND = 0xdcdcdc; // neutral grey; the tests count pixels that differ from it
  const SKIN = 0xc98f76;
  const FOV = 28; // degrees, vertical
  const YAW = 18; // degrees: the camera starts slightly to the face's left (the viewer's right)
  const PITCH = 6; // degrees above the face's centre
  const MARGIN = 1.05; // the framed box fills 1/MARGIN of the view's height or width

  const body = document.body;
  const $ = (id) => document.getElementById(id);
  const playButton = $('play');
  const seekSlider = $('seek');
  const clockLabel = $('clock');
  const loopBox = $('loop');
  const message = $('message');

  window.trisemeReady = false;
  window.trisemeTime = 0;
  window.trisemeError = null;
  body.dataset.ready = '0';

  function fail(text) {
    window.trisemeError = text;
    body.dataset.error = text;
    message.textContent = text;
    message.hidden = false;
    playButton.disabled = true;
    seekSlider.disabled = true;
    console.error('triseme viewer: ' + text);
  }

  function decodeBlock(id) {
    const el = $(id);
    if (!el) return null;
    const text = el.textContent.replace(/\s+/g, '');
    const binary = atob(text);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return bytes;
  }

  function parseHold(value) {
    if (value === null) return null;
    const t = Number(value);
    if (value.trim() === '' || !Number.isFinite(t) || t < 0) {
      fail('the query parameter t=' + value + ' is not a time in seconds (a number at least 0)');
      return null;
    }
    return t;
  }

  const params = new URLSearchParams(window.location.search);
  const hold = parseHold(params.get('t'));
  if (window.trisemeError) return;

  // ---- three.js scene -------------------------------------------------------------------------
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

  // Dragging turns the camera around the face, the wheel zooms, a double click resets.
  const view = { yaw: YAW, pitch: PITCH, zoom: 1 };
  const center = new THREE.Vector3();
  const size = new THREE.Vector3(1, 1, 1);
  let mixer = null;
  let action = null;
  let animationLength = 0; // seconds: frames / fps
  let audio = null;
  let duration = 0; // the clock's period: the audio's length with audio, else the animation's

  function resize() {
    const canvas = renderer.domElement;
    const width = canvas.clientWidth || 1;
    const height = canvas.clientHeight || 1;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    frame();
  }

  // Frames the face: seen from a frontal direction turned YAW degrees sideways and PITCH
  // degrees up, its bounding box (as that direction sees it) fills 1/MARGIN of the view; the key
  // light comes from above left of the camera, a weak fill from the right.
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
    // Half extents across and up the view, and half the depth along it.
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

  // ---- clock -----------------------------------------------------------------------------------
  let playing = false;
  let baseTime = 0; // without audio: the time at `startedAt`, or the held time when paused
  let startedAt = 0;
  let dragging = false;

  function now() {
    if (audio) return audio.currentTime;
    if (!playing) return baseTime;
    let t = baseTime + (performance.now() - startedAt) / 1000;
    if (t >= duration) {
      if (loopBox.checked && duration > 0) {
        t %= duration;
      } else {
        t = duration;
        playing = false;
        baseTime = t;
        showPlaying();
      }
    }
    return t;
  }

  function showPlaying() {
    body.dataset.playing = playing ? '1' : '0';
    playButton.textContent = playing ? 'Pause' : 'Play';
    playButton.setAttribute('aria-pressed', playing ? 'true' : 'false');
  }

  function play() {
    if (audio) {
      if (audio.ended || audio.currentTime >= duration) audio.currentTime = 0;
      const started = audio.play();
      playing = true;
      if (started && started.catch) {
        started.catch(() => {
          // Autoplay without a click is refused by most browsers: wait for the button.
          playing = false;
          showPlaying();
        });
      }
    } else {
      if (baseTime >= duration) baseTime = 0;
      startedAt = performance.now();
      playing = duration > 0;
    }
    showPlaying();
  }

  function pause() {
    if (audio) {
      audio.pause();
    } else {
      baseTime = now();
    }
    playing = false;
    showPlaying();
  }

  function seek(t) {
    const clamped = Math.min(Math.max(Number(t) || 0, 0), duration);
    if (audio) {
      audio.currentTime = clamped;
    } else {
      baseTime = clamped;
      startedAt = performance.now();
    }
  }

  function pose(t) {
    if (action) {
      action.time = t;
      mixer.update(0);
    }
  }

  function formatTime(t) {
    return t.toFixed(2);
  }

  let readyPending = true;
  function draw() {
    const t = now();
    pose(t);
    showShape(t);
    renderer.render(scene, camera);
    window.trisemeTime = t;
    body.dataset.time = t.toFixed(3);
    if (!dragging) seekSlider.value = String(t);
    clockLabel.textContent = formatTime(t) + ' / ' + formatTime(duration) + ' s';
    if (readyPending) {
      readyPending = false;
      window.trisemeReady = true;
      body.dataset.ready = '1';
    }
    window.requestAnimationFrame(draw);
  }

  // ---- mouth shapes (Rhubarb cues) -------------------------------------------------------------
  // Each shape as a simple drawing: the lips' half-width, the opening's half-width and height,
  // which teeth show, and whether the tongue does. Meanings as in Rhubarb's README.
  const SHAPES = {
    A: { lips: 46, w: 0, h: 0, meaning: 'closed: P, B, M' },
    B: { lips: 48, w: 35, h: 9, upper: true, lower: true, meaning: 'slightly open, clenched teeth: most consonants, EE' },
    C: { lips: 48, w: 35, h: 20, upper: true, meaning: 'open: EH, AE' },
    D: { lips: 51, w: 39, h: 34, upper: true, tongue: 'low', meaning: 'wide open: AA' },
    E: { lips: 38, w: 23, h: 20, meaning: 'slightly rounded: AO, ER' },
    F: { lips: 27, w: 9, h: 10, meaning: 'puckered: UW, OW, W' },
    G: { lips: 46, w: 32, h: 10, upper: true, bite: true, meaning: 'teeth on the lower lip: F, V' },
    H: { lips: 48, w: 32, h: 21, upper: true, tongue: 'high', meaning: 'tongue raised: L' },
    X: { lips: 43, w: 0, h: 0, idle: true, meaning: 'rest (pauses)' },
  };
  const mouthPanel = $('mouth');
  let cues = null; // [[start, letter], ...], starts ascending
  let shownShape = null;

  function mouthSvg(letter) {
    const d = SHAPES[letter];
    const cx = 60;
    const cy = 40;
    const lipH = 13 + d.h / 2;
    let svg = '<svg viewBox="0 0 120 80" width="120" height="80" aria-hidden="true">';
    svg += `<ellipse cx="${cx}" cy="${cy}" rx="${d.lips}" ry="${lipH}" fill="#b5525a" stroke="#7a2a32" stroke-width="1.5"/>`;
    if (d.h === 0) {
      const bow = d.idle ? 4 : 0.5;
      svg += `<path d="M ${cx - d.lips + 3} ${cy} Q ${cx} ${cy + bow} ${cx + d.lips - 3} ${cy}" fill="none" stroke="#5b1a20" stroke-width="2.5" stroke-linecap="round"/>`;
    } else {
      svg += '<clipPath id="mouth-opening">';
      svg += `<ellipse cx="${cx}" cy="${cy}" rx="${d.w}" ry="${d.h / 2}"/></clipPath>`;
      svg += `<ellipse cx="${cx}" cy="${cy}" rx="${d.w}" ry="${d.h / 2}" fill="#3a0f14"/>`;
      svg += '<g clip-path="url(#mouth-opening)">';
      const top = cy - d.h / 2;
      const bottom = cy + d.h / 2;
      if (d.tongue === 'low') svg += `<ellipse cx="${cx}" cy="${bottom}" rx="${d.w * 0.7}" ry="${d.h * 0.3}" fill="#d0646c"/>`;
      if (d.tongue === 'high') svg += `<ellipse cx="${cx}" cy="${top + 7}" rx="${d.w * 0.45}" ry="${d.h * 0.45}" fill="#d0646c"/>`;
      const upper = d.bite ? d.h * 0.85 : d.lower ? d.h / 2 : Math.min(7, d.h / 3);
      if (d.upper) svg += `<rect x="${cx - d.w}" y="${top}" width="${2 * d.w}" height="${upper}" fill="#f6f4ee"/>`;
      if (d.lower) svg += `<rect x="${cx - d.w}" y="${cy}" width="${2 * d.w}" height="${d.h / 2}" fill="#ecebe4"/>`;
      if (d.upper && d.lower) svg += `<line x1="${cx - d.w}" y1="${cy}" x2="${cx + d.w}" y2="${cy}" stroke="#9a9a92" stroke-width="1"/>`;
      svg += '</g>';
    }
    return svg + '</svg>';
  }

  // The cue at time t: the last one starting at or before it (the first one before it).
  function shapeAt(t) {
    let lo = 0;
    let hi = cues.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (cues[mid][0] <= t) lo = mid;
      else hi = mid - 1;
    }
    return cues[lo][1];
  }

  function showShape(t) {
    if (!cues) return;
    const letter = shapeAt(t);
    if (letter === shownShape) return;
    shownShape = letter;
    body.dataset.shape = letter;
    mouthPanel.innerHTML =
      mouthSvg(letter) +
      `<div id="mouth-letter">${letter}</div><div id="mouth-meaning">${SHAPES[letter].meaning}</div>`;
  }

  if (mouthPanel) {
    try {
      cues = JSON.parse($('triseme-cues').textContent);
      if (!Array.isArray(cues) || cues.length === 0 || !cues.every((c) => SHAPES[c[1]] && Number.isFinite(c[0]))) {
        throw new Error('expected [[start, shape], ...] with Rhubarb shapes');
      }
    } catch (e) {
      fail('the embedded mouth cues cannot be read: ' + e.message);
      return;
    }
    mouthPanel.hidden = false;
  }

  // ---- controls --------------------------------------------------------------------------------
  playButton.addEventListener('click', () => (playing ? pause() : play()));
  loopBox.addEventListener('change', () => {
    if (audio) audio.loop = loopBox.checked;
  });
  seekSlider.addEventListener('input', () => {
    dragging = true;
    seek(Number(seekSlider.value));
  });
  seekSlider.addEventListener('change', () => {
    dragging = false;
  });
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target === body) {
      e.preventDefault();
      if (playing) pause();
      else play();
    }
  });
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

  // ---- start -----------------------------------------------------------------------------------
  function start() {
    duration = audio ? audio.duration : animationLength;
    if (!Number.isFinite(duration) || duration < 0) duration = animationLength;
    body.dataset.duration = duration.toFixed(3);
    seekSlider.max = String(duration);
    seekSlider.step = 'any';
    window.triseme = {
      play,
      pause,
      seek,
      get time() {
        return window.trisemeTime;
      },
      get playing() {
        return playing;
      },
      duration,
      animationLength,
      hasAudio: audio !== null,
      threeRevision: THREE.REVISION,
    };
    resize();
    if (hold !== null) {
      seek(hold);
      showPlaying();
    } else {
      play();
    }
    window.requestAnimationFrame(draw);
  }

  // The clip's length: the last keyframe (frame n is keyed at its centre, (n + 0.5) / fps) plus
  // half a frame, i.e. frames / fps; a single keyframe counts as one frame of 1/25 s.
  function clipLength(clip) {
    let last = 0;
    let spacing = 0;
    for (const track of clip.tracks) {
      const times = track.times;
      if (times.length === 0) continue;
      last = Math.max(last, times[times.length - 1]);
      if (times.length > 1) spacing = Math.max(spacing, times[1] - times[0]);
    }
    // Keyframe times are f32: round to the microsecond so 75 frames at 25 fps last 3 s, not 3.0000000186.
    return Math.round((last + (spacing > 0 ? spacing / 2 : 0.02)) * 1e6) / 1e6;
  }

  function onLoad(gltf) {
    const root = gltf.scene;
    root.traverse((node) => {
      if (node.isMesh) {
        // Flat shading takes each facet's normal from the morphed positions (the file has no
        // normal targets), so an opening mouth is lit as it moves.
        node.material = new THREE.MeshStandardMaterial({
          color: SKIN,
          roughness: 0.7,
          metalness: 0,
          flatShading: true,
          side: THREE.DoubleSide,
        });
        // Back faces (the inside of the lips, seen through an open mouth) are drawn dark red.
        node.material.onBeforeCompile = (shader) => {
          shader.fragmentShader = shader.fragmentShader.replace(
            '#include <color_fragment>',
            '#include <color_fragment>\n\tif (!gl_FrontFacing) diffuseColor.rgb *= vec3(0.45, 0.16, 0.16);',
          );
        };
        node.frustumCulled = false;
      }
    });
    scene.add(root);
    const box = new THREE.Box3().setFromObject(root);
    if (box.isEmpty()) {
      fail('the animation file has an empty mesh');
      return;
    }
    box.getCenter(center);
    box.getSize(size);
    size.max(new THREE.Vector3(1e-6, 1e-6, 1e-6));
    const clip = gltf.animations[0];
    if (clip) {
      mixer = new THREE.AnimationMixer(root);
      action = mixer.clipAction(clip);
      action.play();
      animationLength = clipLength(clip);
    }
    const wav = decodeBlock('triseme-wav');
    if (wav === null) {
      start();
      return;
    }
    audio = new Audio();
    audio.preload = 'auto';
    audio.loop = loopBox.checked;
    audio.addEventListener('ended', () => {
      playing = false;
      showPlaying();
    });
    audio.addEventListener('pause', () => {
      playing = false;
      showPlaying();
    });
    audio.addEventListener('play', () => {
      playing = true;
      showPlaying();
    });
    audio.addEventListener('loadedmetadata', start, { once: true });
    audio.addEventListener('error', () => fail('this browser cannot play the embedded WAV audio'), {
      once: true,
    });
    audio.src = URL.createObjectURL(new Blob([wav], { type: 'audio/wav' }));
  }

  let glb;
  try {
    glb = decodeBlock('triseme-glb');
  } catch (e) {
    fail('the embedded animation is not base64: ' + e.message);
    return;
  }
  new THREE.GLTFLoader().parse(glb.buffer, '', onLoad, (e) =>
    fail('cannot read the embedded .glb: ' + (e && e.message ? e.message : String(e))),
  );
})();
