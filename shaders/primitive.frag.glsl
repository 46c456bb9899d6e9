#version 430 core
// Fragment stage of the ray-cast impostors (GL backend): the exact nearest positive depth of
// one quadric at this pixel, the per-pixel arithmetic of the CPU backend's kernels
// (src/render/reference/reference_renderer.cpp, hitDepth) operation for operation, fused
// multiply-adds included; `precise` keeps the compiler from re-associating or fusing anything
// else. Misses are discarded; a hit writes its linear depth (mm) to the R32F target and
// z · 2⁻²⁰ to the depth buffer, an exact scaling, so the depth test keeps the nearest surface
// exactly as the CPU's minimum does (surfaces beyond 2²⁰ mm ≈ 1 km are clamped).

flat in vec3 vW0;
flat in vec3 vWu;
flat in vec3 vWv;
flat in vec3 vQ0;
flat in vec3 vQu;
flat in vec3 vQv;
flat in vec4 vShape;  // z0, k, len, taper2
flat in ivec4 vKind;  // type, caps, ox, oy
flat in ivec2 vTileOrigin;

layout(location = 0) out float outDepth;

void main() {
  float kInf = uintBitsToFloat(0x7F800000u);  // not a global const: glslang rejects that form
  ivec2 pixel = ivec2(gl_FragCoord.xy) - vTileOrigin;
  precise float fu = float(pixel.x - vKind.z);
  precise float fv = float(pixel.y - vKind.w);
  precise vec3 w = fma(vec3(fu), vWu, fma(vec3(fv), vWv, vW0));
  precise vec3 q = fma(vec3(fu), vQu, fma(vec3(fv), vQv, vQ0));
  float z0 = vShape.x;
  precise float best = kInf;
  if (vKind.x == 0) {
    precise float a = fma(w.z, w.z, fma(w.y, w.y, w.x * w.x));
    precise float b = fma(q.z, w.z, fma(q.y, w.y, q.x * w.x));
    precise float c = fma(q.z, q.z, fma(q.y, q.y, fma(q.x, q.x, -1.0)));
    precise float disc = fma(b, b, -(a * c));
    if (!(disc >= 0.0)) discard;
    best = (-b - sqrt(disc)) / a;
  } else {
    float k = vShape.y, len = vShape.z, taper2 = vShape.w;
    precise float g = fma(k, q.z, 1.0), h = k * w.z;
    precise float a = fma(-h, h, fma(w.y, w.y, w.x * w.x));
    precise float b = fma(-g, h, fma(q.y, w.y, q.x * w.x));
    precise float c = fma(-g, g, fma(q.y, q.y, q.x * q.x));
    precise float disc = fma(b, b, -(a * c));
    if (disc >= 0.0) {
      precise float s = sqrt(disc);
      precise float m = -b - ((floatBitsToUint(b) & 0x80000000u) != 0u ? -s : s);
      precise float inv = 1.0 / (a * m);
      precise float r1 = (m * m) * inv, r2 = (c * a) * inv;
      if (vKind.y == 2) {
        // The camera is outside the double cone and the caps are covered: the nearer root.
        precise float rn = min(r1, r2);
        precise float zn = fma(rn, w.z, q.z);
        if (!(zn >= 0.0 && zn <= len)) discard;
        best = rn;
      } else {
        precise float z1 = fma(r1, w.z, q.z), z2 = fma(r2, w.z, q.z);
        if (z1 >= 0.0 && z1 <= len && r1 < best) best = r1;
        if (z2 >= 0.0 && z2 <= len && r2 < best) best = r2;
      }
    }
    if (vKind.y == 1) {
      precise float iwz = 1.0 / w.z;
      precise float r3 = -q.z * iwz;
      precise float x3 = fma(r3, w.x, q.x), y3 = fma(r3, w.y, q.y);
      if (fma(y3, y3, x3 * x3) <= 1.0 && r3 < best) best = r3;
      precise float r4 = (len - q.z) * iwz;
      precise float x4 = fma(r4, w.x, q.x), y4 = fma(r4, w.y, q.y);
      if (fma(y4, y4, x4 * x4) <= taper2 && r4 < best) best = r4;
    }
  }
  if (!(best < kInf)) discard;
  precise float z = z0 + best;
  if (!(z > 0.0)) discard;
  outDepth = z;
  gl_FragDepth = min(z * exp2(-20.0), 0.99999994);
}
