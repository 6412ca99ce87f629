#version 450
#extension GL_GOOGLE_include_directive : require
// Final gather hemicube face: every prepared triangle (non-indexed, vertex 3t+k = corner k of
// triangle t) projected like the form-factor hemicubes, carrying its lightmap position.
#include "hemicube_project.glsl"
#include "gather_hemicube.glsl"
layout(location = 0) flat out uint back;
layout(location = 1) out vec2 texel;

void main() {
  vec3 d = pos[gl_VertexIndex].xyz - pc.eye.xyz;
  gl_Position = hemicubeClip(d, pc.right.xyz, pc.up.xyz, pc.fwd.xyz, pc.params);
  // Seen from behind: occludes and reads 0, as a back-face hit of the CPU back end's rays.
  back = dot(tri[gl_VertexIndex / 3].normal.xyz, d) >= 0.0 ? 1u : 0u;
  // Affine on the triangle, so the rasteriser's perspective-correct interpolation is exact.
  texel = uv[gl_VertexIndex];
}
