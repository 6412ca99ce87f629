#version 450
#extension GL_GOOGLE_include_directive : require
// Hemicube face projection of element triangles (non-indexed: vertex 3e+k is corner k of
// element e); the projection is hemicube_project.glsl's.
#include "hemicube_project.glsl"
layout(std430, binding = 0) readonly buffer Pos { vec4 pos[]; };
layout(std430, binding = 1) readonly buffer Nrm { vec4 nrm[]; };
layout(push_constant) uniform Push {
  vec4 eye, right, up, fwd;
  vec4 params;   // sy, oy, near, far
} pc;
layout(location = 0) flat out uint back;

void main() {
  vec3 d = pos[gl_VertexIndex].xyz - pc.eye.xyz;
  gl_Position = hemicubeClip(d, pc.right.xyz, pc.up.xyz, pc.fwd.xyz, pc.params);
  // Seen from behind: occludes, contributes nothing (same rule as the Embree back end).
  back = dot(nrm[gl_VertexIndex / 3].xyz, d) >= 0.0 ? 1u : 0u;
}
