#version 450
// raster_count.vert for the blended counter (CounterRaster on a CPU device): no counter image.
#extension GL_GOOGLE_include_directive : require
#define RASTER_BLEND
#include "raster_common.glsl"
void main() {
  vec2 s = roundEven(corners[gl_VertexIndex] * pc.scale) * pc.invScale;
  gl_Position = vec4((s - pc.centre) * pc.invHalf, 0.0, 1.0);
}
