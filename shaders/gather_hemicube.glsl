// The final gather's hemicube raster (src/lightmap/gather_gpu.cpp): prepared triangles seen from
// a texel's point, each fragment the exitance of the texel its hit point falls in:
// albedo(triangle) * radiance[page * groups + group][texel], the texel picked as the CPU back
// end's texelOf does (nearest, floor of the lightmap position, clamped to the page). Push
// constants: the C++ twin is GatherRasterPush in gather_gpu.cpp (same layout, size asserted).
struct GatherTriangle {
  vec4 normal;    // geometric normal (w unused)
  vec4 albedo;    // rgb clamped to [0,1] (w unused)
  uvec4 page;     // page, its width, its height, 0
};
layout(std430, binding = 0) readonly buffer Pos { vec4 pos[]; };                 // 3 per triangle
layout(std430, binding = 1) readonly buffer Tri { GatherTriangle tri[]; };       // 1 per triangle
layout(std430, binding = 2) readonly buffer Uv { vec2 uv[]; };                   // 3 per triangle, texels
layout(binding = 3) uniform sampler2DArray radiance;                             // layer page*groups+group
layout(push_constant) uniform Push {
  vec4 eye, right, up, fwd;
  vec4 params;    // sy, oy, near, far (hemicube_project.glsl)
  uvec4 groups;   // first group of this pass, groups in the scene, 0, 0
} pc;
