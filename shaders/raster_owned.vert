#version 450
// Counter raster with owned tiles (CounterRaster::countOwnTiles): as raster_count.vert, and each
// triangle passes on the tile it belongs to.
#extension GL_GOOGLE_include_directive : require
#include "raster_common.glsl"
layout(std430, binding = 2) readonly buffer TriangleTile { uint triangleTile[]; };
layout(location = 0) flat out uint tile;
void main() {
  vec2 s = roundEven(corners[gl_VertexIndex] * pc.scale) * pc.invScale;
  gl_Position = vec4((s - pc.centre) * pc.invHalf, 0.0, 1.0);
  tile = triangleTile[gl_VertexIndex / 3];
}
