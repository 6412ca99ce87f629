#version 450
// Counter raster with owned tiles, centre mode: +1 per covered texel, and the tile's stats count
// the texel when its count becomes 1 (used) and when it becomes 2 (overlap). Every fragment of a
// texel belongs to the same tile (the caller keeps tiles apart), so no reduction pass is needed.
#extension GL_GOOGLE_include_directive : require
#include "raster_common.glsl"
layout(std430, binding = 3) buffer Stats { uvec2 stats[]; };  // (used, overlap) per tile
layout(location = 0) flat in uint tile;
void main() {
  uint before = imageAtomicAdd(counter, ivec2(gl_FragCoord.xy), 1u);
  if (before == 0u) atomicAdd(stats[tile].x, 1u);
  else if (before == 1u) atomicAdd(stats[tile].y, 1u);
}
