// Hemicube face projection shared by the form-factor item pass (hemicube_item.vert) and the
// final gather (gather_hemicube.vert), so both see the same pixels. The face looks along `fwd`;
// clip y = sy*y + oy*z maps the top face (sy=1, oy=0) or the upper half of a side face (sy=2,
// oy=-1) onto the viewport. Depth is reversed, near/z (compare GREATER, clear 0): float keeps
// its relative precision at every distance, where the usual depth near 1 cannot separate a light
// 1 mm under a ceiling seen from metres away. Triangles closer than `near` are clipped
// (clip z = near > w). params = (sy, oy, near, far).
vec4 hemicubeClip(vec3 d, vec3 right, vec3 up, vec3 fwd, vec4 params) {
  float x = dot(d, right), y = dot(d, up), z = dot(d, fwd);
  return vec4(x, params.x * y + params.y * z, params.z, z);
}
