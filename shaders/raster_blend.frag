#version 450
// Counter raster, centre mode, by additive blending (CounterRaster on a CPU device): every fragment
// adds 1.0 to an R32_SFLOAT attachment. Sums of ones are exact in float up to 2^24, and blending
// needs no atomics: on llvmpipe the whole count is about a third cheaper than with image atomics.
layout(location = 0) out float count;
void main() { count = 1.0; }
