#version 450
// Counter raster, centre mode, into a storage buffer: +1 per covered texel. On a CPU device the
// buffer is host memory, so the counts need no copy out of an image, and a buffer atomic is
// cheaper there than an image one.
#extension GL_GOOGLE_include_directive : require
#define COUNTER_BUFFER
#include "raster_common.glsl"
void main() {
  const uvec2 p = uvec2(gl_FragCoord.xy);
  atomicAdd(counts[p.y * uint(pc.width) + p.x], 1u);
}
