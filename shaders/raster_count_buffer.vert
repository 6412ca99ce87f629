#version 450
// raster_count.vert for the buffer counter (CounterRaster on a CPU device).
#extension GL_GOOGLE_include_directive : require
#define COUNTER_BUFFER
#include "raster_common.glsl"
void main() {
  vec2 s = roundEven(corners[gl_VertexIndex] * pc.scale) * pc.invScale;
  gl_Position = vec4((s - pc.centre) * pc.invHalf, 0.0, 1.0);
}
