#version 450
// radiance = base colour * sum_g(weight_g * lightmap_g) + emission; pixel = sRGB(clamp(exposure
// * radiance)). Lightmap texels are irradiance / pi, so albedo * texel is outgoing radiance.
layout(set = 0, binding = 1) uniform sampler2DArray lightmaps;
layout(set = 0, binding = 2) uniform sampler2D albedoTexture;
layout(set = 0, binding = 3) uniform sampler2D emissionTexture;
layout(std430, set = 0, binding = 4) readonly buffer Weights { float weights[]; };
layout(push_constant) uniform Push {
  mat4 viewProj;
  vec4 albedo;
  vec4 emission;
  uint layers;
  uint mode;
  float exposure;
  uint textures;
  uint firstLayer; // layer of group 0 on this draw's page (pages after one another, groups within)
} pc;

layout(location = 0) in vec2 vUV0;
layout(location = 1) in vec2 vUV1;
layout(location = 2) in vec3 vColor;
layout(location = 0) out vec4 outColor;

vec3 srgbEncode(vec3 c) {
  vec3 lo = c * 12.92;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

void main() {
  vec3 base = pc.albedo.rgb;
  if ((pc.textures & 1u) != 0u) base *= texture(albedoTexture, vUV0).rgb;
  vec3 light = vec3(0.0);
  if (pc.mode == 0u) {
    for (uint l = 0u; l < pc.layers; ++l)
      light += weights[l] * texture(lightmaps, vec3(vUV1, float(pc.firstLayer + l))).rgb;
  } else {
    light = vColor;
  }
  vec3 emission = pc.emission.rgb;
  if ((pc.textures & 2u) != 0u) emission *= texture(emissionTexture, vUV0).rgb;
  vec3 c = clamp((base * light + emission) * pc.exposure, 0.0, 1.0);
  outColor = vec4(srgbEncode(c), 1.0);
}
