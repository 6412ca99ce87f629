// Shared by the counter-raster shaders (see src/gpu/raster_count.cpp for the exactness argument).
// Corners are snapped to the sub-pixel grid, then mapped to clip space as (p - centre) / S with
// S a power of two and the viewport [centre - S, centre + S]: every step is exact in float, so
// the rasteriser sees framebuffer coordinates equal to the snapped texel coordinates.
layout(std430, binding = 0) readonly buffer Corners { vec2 corners[]; };
#ifndef RASTER_BLEND
layout(r32ui, binding = 1) uniform uimage2D counter;
#endif
layout(push_constant) uniform Push {
  vec2 centre;     // viewport centre, integer framebuffer coordinates
  float invHalf;   // 1 / S
  float scale;     // 2^bits
  float invScale;  // 2^-bits
  int bits;        // sub-pixel bits
  int width, height;
} pc;
