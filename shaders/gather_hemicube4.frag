#version 450
#extension GL_GOOGLE_include_directive : require
// Final gather hemicube fragment for 4 light group(s) per pass (one RGBA32F attachment each):
// rgb = exitance of the hit texel, a = 0; the clear value (0,0,0,1) marks the pixels that see
// the sky. Back faces write 0 (they block, reflect nothing).
#define GATHER_SLOTS 4
#include "gather_hemicube_frag.glsl"
