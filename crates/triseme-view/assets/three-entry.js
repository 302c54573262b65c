// The parts of three.js that the triseme viewer page uses. `refresh-three.sh` bundles this file
// with esbuild into `three.bundle.min.js`, an IIFE that defines the global `THREE`; add a name
// here (and re-run the script) before using it in `viewer.js`.
export {
  AnimationMixer,
  Box3,
  Color,
  DirectionalLight,
  DoubleSide,
  HemisphereLight,
  MeshStandardMaterial,
  PerspectiveCamera,
  REVISION,
  SRGBColorSpace,
  Scene,
  Vector3,
  WebGLRenderer,
} from 'three';
export { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
