#version 450
// Final gather: one workgroup per hemicube tile of one group's attachment sums
// w[pixel] * (rgb, a) over the tile's R x 3R pixels (w = the delta form factors, summing to 1):
// rgb = irradiance from surfaces, a = the share of the hemicube that sees the sky. Each thread
// adds a fixed stride of pixels, then a fixed tree in shared memory: the same order every run,
// so the same bits (float atomics would not be).
layout(local_size_x = 256) in;
layout(binding = 0, rgba32f) uniform readonly image2D strip;
layout(std430, binding = 1) readonly buffer Weight { float w[]; };
layout(std430, binding = 2) buffer Result { vec4 result[]; };
layout(push_constant) uniform Push {
  uint R, tilesX, hemicubes, stride;   // stride: groups per hemicube in result
  uint slot;                           // result[k * stride + slot]
} pc;
shared vec4 part[256];

void main() {
  const uint k = gl_WorkGroupID.x, lid = gl_LocalInvocationID.x;
  if (k >= pc.hemicubes) return;   // uniform per workgroup
  const uint H = 3u * pc.R, tx = k % pc.tilesX, ty = k / pc.tilesX;
  vec4 s = vec4(0.0);
  for (uint p = lid; p < pc.R * H; p += 256u) {
    const uint x = p % pc.R, y = p / pc.R;
    s += w[p] * imageLoad(strip, ivec2(tx * pc.R + x, ty * H + y));
  }
  part[lid] = s;
  barrier();
  for (uint h = 128u; h > 0u; h >>= 1u) {
    if (lid < h) part[lid] += part[lid + h];
    barrier();
  }
  if (lid == 0u) result[k * pc.stride + pc.slot] = part[0];
}
