// Body of gather_hemicube{1,4}.frag: GATHER_SLOTS colour attachments, slot j = group
// pc.groups.x + j (slots past the last group write 0).
#include "gather_hemicube.glsl"
layout(location = 0) flat in uint back;
layout(location = 1) in vec2 texel;
layout(location = 0) out vec4 exitance[GATHER_SLOTS];

void main() {
  for (int j = 0; j < GATHER_SLOTS; ++j) exitance[j] = vec4(0.0);
  if (back != 0u) return;
  GatherTriangle t = tri[gl_PrimitiveID];
  const ivec2 size = ivec2(t.page.yz);
  const ivec2 q = clamp(ivec2(floor(texel)), ivec2(0), size - 1);
  for (int j = 0; j < GATHER_SLOTS; ++j) {
    const uint g = pc.groups.x + uint(j);
    if (g >= pc.groups.y) break;
    const int layer = int(t.page.x * pc.groups.y + g);
    exitance[j] = vec4(t.albedo.rgb * texelFetch(radiance, ivec3(q, layer), 0).rgb, 0.0);
  }
}
