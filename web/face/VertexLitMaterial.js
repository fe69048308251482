// The face's materials: per-vertex (Gouraud) lighting — a hemisphere ambient, a warm key
// and a cool fill light, a highlight — over the vertex colours (skin) or one colour (eyes,
// teeth, head). Software WebGL (SwiftShader,
// headless tests, machines without a GPU) spends most of a frame shading fragments; with
// lighting done on the 468 vertices the fragment shader only interpolates a colour.
import * as THREE from 'three';

const vertexShader = /* glsl */ `
uniform vec3 keyDirection;   // toward the light, view space
uniform vec3 fillDirection;
uniform vec3 keyColor;
uniform vec3 fillColor;
uniform vec3 skyColor;
uniform vec3 groundColor;
uniform float shininess;
uniform float specular;
uniform vec3 baseColor;
varying vec3 vColor;
void main() {
  vec4 viewPosition = modelViewMatrix * vec4(position, 1.0);
  vec3 n = normalize(normalMatrix * normal);
  vec3 toEye = normalize(-viewPosition.xyz);
  vec3 ambient = mix(groundColor, skyColor, 0.5 + 0.5 * n.y);
  float key = max(dot(n, keyDirection), 0.0);
  float fill = max(dot(n, fillDirection), 0.0);
  float highlight = specular * pow(max(dot(n, normalize(keyDirection + toEye)), 0.0), shininess) * step(0.0, key);
#ifdef USE_COLOR
  vec3 albedo = color;
#else
  vec3 albedo = baseColor;
#endif
  vColor = albedo * (ambient + keyColor * key + fillColor * fill) + vec3(highlight);
  gl_Position = projectionMatrix * viewPosition;
}`;

const fragmentShader = /* glsl */ `
varying vec3 vColor;
void main() {
  gl_FragColor = vec4(vColor, 1.0);
  #include <colorspace_fragment>
}`;

export class VertexLitMaterial extends THREE.ShaderMaterial {
  /**
   * Light directions are given in world space and fixed to `camera` (which does not move).
   * @param {THREE.Camera} camera
   * @param {{color?: number|THREE.Color, specular?: number, shininess?: number, side?: number}} [o] no color: vertex colours
   */
  constructor(camera, { color, specular = 0.06, shininess = 16, side = THREE.FrontSide } = {}) {
    const toView = (x, y, z) => new THREE.Vector3(x, y, z).normalize().transformDirection(camera.matrixWorldInverse);
    camera.updateMatrixWorld();
    super({
      vertexShader, fragmentShader, vertexColors: color === undefined, side,
      uniforms: {
        keyDirection: { value: toView(14, 16, 34) },
        fillDirection: { value: toView(-22, 2, 20) },
        keyColor: { value: new THREE.Color(1.0, 0.93, 0.86).multiplyScalar(0.95) },
        fillColor: { value: new THREE.Color(0.62, 0.7, 0.95).multiplyScalar(0.28) },
        skyColor: { value: new THREE.Color(0.42, 0.4, 0.38) },
        groundColor: { value: new THREE.Color(0.16, 0.12, 0.1) },
        shininess: { value: shininess },
        specular: { value: specular },
        baseColor: { value: new THREE.Color(color ?? 0xffffff) },
      },
    });
  }
}
