// three.js side of the comparison: query parameters
//   glb=URL  w=W  h=H  eye=x,y,z  target=x,y,z  up=x,y,z  fov=degrees (vertical)
//   weights=group:w,group:w,...   (optional) mix the light groups listed in each material's
//                                 extras.radatlas.lightmaps, missing groups weigh 1; without it
//                                 the MOZ_lightmap texture alone is shown (the mix at weight 1)
// The output is the canvas as a data URL in #out, or "error: ..." there.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// MOZ_lightmap {index, texCoord, intensity}: the texture becomes material.lightMap on the uv
// channel texCoord (three >= r151 names TEXCOORD_1 'uv1' and selects it with texture.channel).
class MozLightmapPlugin {
  constructor(parser) {
    this.parser = parser;
    this.name = 'MOZ_lightmap';
  }
  async extendMaterialParams(materialIndex, params) {
    const def = this.parser.json.materials[materialIndex];
    const ext = def && def.extensions && def.extensions.MOZ_lightmap;
    if (!ext) return;
    const texture = await this.parser.loadTexture(ext.index);
    texture.channel = ext.texCoord !== undefined ? ext.texCoord : 1;
    texture.colorSpace = THREE.SRGBColorSpace;  // the PNG is sRGB-encoded (bake.json "png")
    texture.flipY = false;
    texture.needsUpdate = true;
    params.lightMap = texture;
    params.lightMapIntensity = ext.intensity !== undefined ? ext.intensity : 1;
  }
}

// Light groups: radatlas lists every group's lightmap in material.extras.radatlas.lightmaps
// ({group, index, texCoord, intensity}; GLTFLoader puts extras into material.userData). The first
// group becomes material.lightMap; the others are added to the same irradiance in the shader, so
// irradiance = sum_g weight_g * intensity_g * texel_g, as three.js does for its one lightMap.
async function mixLightGroups(parser, material, weights) {
  const list = material.userData && material.userData.radatlas && material.userData.radatlas.lightmaps;
  if (!list || list.length === 0) throw new Error(`material '${material.name}' has no extras.radatlas.lightmaps`);
  for (const name of weights.keys())
    if (!list.some((l) => l.group === name)) throw new Error(`no light group '${name}' in material '${material.name}'`);
  const textures = [];
  for (const l of list) {
    const t = await parser.getDependency('texture', l.index);
    t.channel = l.texCoord !== undefined ? l.texCoord : 1;
    t.colorSpace = THREE.SRGBColorSpace;
    t.flipY = false;
    t.needsUpdate = true;
    textures.push(t);
  }
  const w = (l) => (weights.has(l.group) ? weights.get(l.group) : 1) * (l.intensity !== undefined ? l.intensity : 1);
  material.lightMap = textures[0];
  material.lightMapIntensity = w(list[0]);
  const extra = list.slice(1).map((l, k) => ({ map: { value: textures[k + 1] }, intensity: { value: w(l) } }));
  material.onBeforeCompile = (shader) => {
    let decl = '', add = '';
    extra.forEach((e, k) => {
      shader.uniforms[`radatlasLightMap${k}`] = e.map;
      shader.uniforms[`radatlasLightMapIntensity${k}`] = e.intensity;
      decl += `uniform sampler2D radatlasLightMap${k};\nuniform float radatlasLightMapIntensity${k};\n`;
      add += `irradiance += texture2D(radatlasLightMap${k}, vLightMapUv).rgb * radatlasLightMapIntensity${k};\n`;
    });
    shader.fragmentShader = decl + shader.fragmentShader.replace('#include <lights_fragment_maps>',
      '#include <lights_fragment_maps>\n#if defined( RE_IndirectDiffuse ) && defined( USE_LIGHTMAP )\n' + add + '#endif\n');
  };
  material.customProgramCacheKey = () => 'radatlas-groups-' + extra.length;
  material.needsUpdate = true;
}

const out = document.getElementById('out');
function vec(s) {
  const v = s.split(',').map(Number);
  if (v.length !== 3 || v.some((x) => !Number.isFinite(x))) throw new Error('bad vector ' + s);
  return new THREE.Vector3(v[0], v[1], v[2]);
}

async function main() {
  const q = new URLSearchParams(location.search);
  const w = Number(q.get('w') || 256), h = Number(q.get('h') || 256);
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true, alpha: true });
  renderer.setPixelRatio(1);
  renderer.setSize(w, h);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.setClearColor(0x000000, 0);
  document.body.appendChild(renderer.domElement);

  const loader = new GLTFLoader();
  loader.register((parser) => new MozLightmapPlugin(parser));
  const gltf = await loader.loadAsync(q.get('glb'));
  const scene = gltf.scene;
  if (q.get('weights')) {
    const weights = new Map();
    for (const item of q.get('weights').split(',')) {
      const [name, value] = item.split(':');
      if (!name || !Number.isFinite(Number(value))) throw new Error('bad weights item ' + item);
      weights.set(name, Number(value));
    }
    const materials = new Set();
    scene.traverse((o) => { if (o.isMesh) (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => materials.add(m)); });
    for (const m of materials) await mixLightGroups(gltf.parser, m, weights);
  }
  // No punctual lights, no environment: only lightMap (indirect diffuse) and emission, as in
  // radatlas render. Double-sided, as radatlas render does not cull.
  scene.traverse((o) => {
    if (o.isMesh) {
      const mats = Array.isArray(o.material) ? o.material : [o.material];
      for (const m of mats) m.side = THREE.DoubleSide;
    }
  });
  const box = new THREE.Box3().setFromObject(scene);
  const eye = vec(q.get('eye')), target = vec(q.get('target')), up = vec(q.get('up'));
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() * 0.5, 1e-4);
  const dist = eye.distanceTo(box.getCenter(new THREE.Vector3()));
  const far = dist + radius * 1.5, near = Math.max(far * 1e-4, (dist - radius) * 0.5);
  const camera = new THREE.PerspectiveCamera(Number(q.get('fov') || 40), w / h, near, far);
  camera.position.copy(eye);
  camera.up.copy(up);
  camera.lookAt(target);
  renderer.render(scene, camera);
  out.textContent = renderer.domElement.toDataURL('image/png');
}

// chromium --dump-dom with a virtual-time budget dumps the page once virtual time has run out, and
// work done off the main thread (image decoding) does not hold virtual time back: with nothing
// scheduled, virtual time jumps to the end of the budget at once and the page is dumped "pending".
// A timer that ticks until the render is done keeps virtual time advancing in small steps instead.
const keepAlive = setInterval(() => {}, 10);
main().catch((e) => { out.textContent = 'error: ' + (e && e.message ? e.message : e); })
  .finally(() => clearInterval(keepAlive));
