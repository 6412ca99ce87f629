// Geometry of one illumination triangle against one texel square, shared by the splat and
// coverage fragment shaders. Texel (i,j) is the square [i,i+1]x[j,j+1]; gl_FragCoord.xy is its
// centre.

// Closest point of triangle (a,b,c) to p, with its barycentric coordinates (Ericson, Real-Time
// Collision Detection, 5.1.5). Degenerate triangles fall back to the closest edge point.
vec2 closestPointOnSegment(vec2 p, vec2 a, vec2 b, out float t) {
  vec2 ab = b - a;
  float d = dot(ab, ab);
  t = d > 0.0 ? clamp(dot(p - a, ab) / d, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

vec2 closestPointTriangle(vec2 p, vec2 a, vec2 b, vec2 c, out vec3 bary) {
  vec2 ab = b - a, ac = c - a, ap = p - a;
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) { bary = vec3(1, 0, 0); return a; }
  vec2 bp = p - b;
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) { bary = vec3(0, 1, 0); return b; }
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    float v = d1 / (d1 - d3);
    bary = vec3(1.0 - v, v, 0);
    return a + v * ab;
  }
  vec2 cp = p - c;
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) { bary = vec3(0, 0, 1); return c; }
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    float w = d2 / (d2 - d6);
    bary = vec3(1.0 - w, 0, w);
    return a + w * ac;
  }
  float va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = vec3(0, 1.0 - w, w);
    return b + w * (c - b);
  }
  float s = va + vb + vc;
  if (abs(s) < 1e-20) {
    // Zero-area triangle: nearest of its three edges.
    float t0, t1, t2;
    vec2 q0 = closestPointOnSegment(p, a, b, t0);
    vec2 q1 = closestPointOnSegment(p, b, c, t1);
    vec2 q2 = closestPointOnSegment(p, c, a, t2);
    float e0 = dot(q0 - p, q0 - p), e1 = dot(q1 - p, q1 - p), e2 = dot(q2 - p, q2 - p);
    if (e0 <= e1 && e0 <= e2) { bary = vec3(1.0 - t0, t0, 0); return q0; }
    if (e1 <= e2) { bary = vec3(0, 1.0 - t1, t1); return q1; }
    bary = vec3(t2, 0, 1.0 - t2);
    return q2;
  }
  float denom = 1.0 / s;
  float v = vb * denom, w = vc * denom;
  bary = vec3(1.0 - v - w, v, w);
  return a + ab * v + ac * w;
}

// True when the closed triangle and the open texel square centred at `centre` overlap with
// positive area: separating axes x, y and the three edge normals (exact for convex shapes).
// Written out per edge, without a loop over a local array (lavapipe runs such loops slowly).
bool separatedByEdge(vec2 e, vec2 a, vec2 b, vec2 c, vec2 centre) {
  vec2 n = vec2(-e.y, e.x);
  if (dot(n, n) == 0.0) return false;
  float t0 = dot(n, a), t1 = dot(n, b), t2 = dot(n, c);
  float tlo = min(min(t0, t1), t2), thi = max(max(t0, t1), t2);
  float r = 0.5 * (abs(n.x) + abs(n.y)), s = dot(n, centre);
  return !(thi > s - r && tlo < s + r);
}

bool touchesTexel(vec2 centre, vec2 a, vec2 b, vec2 c) {
  vec2 lo = centre - 0.5, hi = centre + 0.5;
  vec2 tmin = min(min(a, b), c), tmax = max(max(a, b), c);
  if (!(tmax.x > lo.x && tmin.x < hi.x && tmax.y > lo.y && tmin.y < hi.y)) return false;
  return !separatedByEdge(b - a, a, b, c, centre) && !separatedByEdge(c - b, a, b, c, centre) &&
         !separatedByEdge(a - c, a, b, c, centre);
}

// Integral over x in [a, b] (a <= b) of clamp(y(x) + 0.5, 0, 1), y the line through p of slope
// m: how much of the column [x, x+dx] x [-0.5, 0.5] lies under the line. The line leaves the
// band at x0 (y = -0.5) and x1 (y = 0.5), both clamped into [a, b]: below the band nothing, in it
// a trapezoid, above it the full height. Clamping the crossings (not dividing an integral by m)
// keeps the rounding within the interval for nearly flat and nearly vertical edges alike.
float bandIntegral(float a, float b, vec2 p, float m) {
  if (m == 0.0) return clamp(p.y + 0.5, 0.0, 1.0) * (b - a);
  float x0 = clamp(p.x + (-0.5 - p.y) / m, a, b), x1 = clamp(p.x + (0.5 - p.y) / m, a, b);
  float lo = min(x0, x1), hi = max(x0, x1);
  float L0 = clamp(p.y + 0.5 + m * (lo - p.x), 0.0, 1.0), L1 = clamp(p.y + 0.5 + m * (hi - p.x), 0.0, 1.0);
  return 0.5 * (L0 + L1) * (hi - lo) + (m > 0.0 ? b - hi : lo - a);
}

// Signed share of edge p -> q (coordinates relative to the texel centre) in the area of its
// polygon inside the texel square: the area under the edge within the square, signed by the
// edge's x direction (the trapezoid rule of scanline coverage, as font rasterisers accumulate).
float edgeAreaInTexel(vec2 p, vec2 q) {
  float dx = q.x - p.x;
  float a = max(min(p.x, q.x), -0.5), b = min(max(p.x, q.x), 0.5);
  if (dx == 0.0 || !(b > a)) return 0.0;
  return sign(dx) * bandIntegral(a, b, p, (q.y - p.y) / dx);
}

// Area of the triangle inside the texel square centred at `centre`: the sum of its edges'
// shares, straight-line code (a Sutherland-Hodgman clip, with its loops over local arrays, was
// three quarters of the splat's time at 4096^2 on a CPU device: lavapipe runs both sides of
// every branch of a SIMD block).
float areaInTexel(vec2 centre, vec2 a, vec2 b, vec2 c) {
  a -= centre;
  b -= centre;
  c -= centre;
  return abs(edgeAreaInTexel(a, b) + edgeAreaInTexel(b, c) + edgeAreaInTexel(c, a));
}
