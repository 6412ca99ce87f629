#version 450
// Preview renderer: unwelded triangles pulled from a storage buffer (3 vertices per triangle).
struct Vertex {
  vec4 position;   // xyz
  vec4 uv;         // xy = TEXCOORD_0 (material), zw = TEXCOORD_1 (lightmap)
  vec4 color;      // rgb = sum of weighted vertex values (Mode::Vertex)
};
layout(std430, set = 0, binding = 0) readonly buffer Vertices { Vertex verts[]; };
layout(push_constant) uniform Push {
  mat4 viewProj;
  vec4 albedo;
  vec4 emission;
  uint layers;
  uint mode;       // 0 lightmap, 1 vertex
  float exposure;
  uint textures;   // bit 0: albedo texture, bit 1: emission texture
  uint firstLayer; // layer of group 0 on this draw's page (pages after one another, groups within)
} pc;

layout(location = 0) out vec2 vUV0;
layout(location = 1) out vec2 vUV1;
layout(location = 2) out vec3 vColor;

void main() {
  Vertex v = verts[gl_VertexIndex];
  vUV0 = v.uv.xy;
  vUV1 = v.uv.zw;
  vColor = v.color.rgb;
  gl_Position = pc.viewProj * vec4(v.position.xyz, 1.0);
}
