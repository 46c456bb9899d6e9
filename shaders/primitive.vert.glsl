#version 430 core
// Vertex stage of the ray-cast impostors (GL backend, src/render/gl/gl_renderer.cpp).
//
// One instance per posed primitive, four vertices (a triangle strip) per instance. Every vertex
// repeats the front end of the CPU backend (src/render/prepare_impl.inl) in double precision:
// the exact screen rectangle of the primitive's silhouette (tangent planes of its end ellipses
// or ellipsoid), clipped to the hypothesis' tile, and the ray-casting coefficients of the
// primitive relative to an origin pixel in the rectangle, rounded to float. The quad covers the
// rectangle's pixel centres in the hypothesis' tile of the render target; the fragment stage
// ray-casts the exact quadric at each of them with those coefficients.
//
// Instances are the raw PrimitiveInstance array of the pass (17 words each, see
// include/handtrack/primitive.hpp): rotation[9] (columns = local axes), translation[3],
// dims[4], then type, part, index, flags as bytes of the last word.

layout(std430, binding = 0) readonly buffer Instances { uint words[]; };

uniform dvec4 uCamera;        // fx, fy, cx, cy of the tile camera
uniform ivec2 uTileSize;      // tile width, height (pixels)
uniform int uPerHypothesis;   // instances per hypothesis
uniform int uColumns;         // tiles per row of the render target
uniform vec2 uTargetSize;     // render target width, height (pixels)

flat out vec3 vW0;
flat out vec3 vWu;
flat out vec3 vWv;
flat out vec3 vQ0;
flat out vec3 vQu;
flat out vec3 vQv;
flat out vec4 vShape;   // z0, k, len, taper2
flat out ivec4 vKind;   // type (0 ellipsoid, 1 cylinder), caps (0, 1, 2: see kernel.hpp), ox, oy
flat out ivec2 vTileOrigin;

const double kGrazing = 1e-6LF;
const double kSlack = 1e-3LF;

float word(int base, int i) { return uintBitsToFloat(words[base + i]); }

// Pixel range along one image axis of a convex set with centre coordinate ca (and cz), form
// entries gaa, gaz, gzz and leading coefficient a2 = cz² − gzz > 0 (see axisRange()).
dvec2 axisRange(double f, double p, double ca, double cz, double gaa, double gaz, double gzz,
                double a2) {
  double alpha = f * ca + p * cz;
  double b1 = alpha * cz - (f * gaz + p * gzz);
  double c0 = alpha * alpha - (f * f * gaa + 2.0 * f * p * gaz + p * p * gzz);
  double s = sqrt(max(b1 * b1 - a2 * c0, 0.0));
  return dvec2((b1 - s) / a2, (b1 + s) / a2);
}

// Bounds accumulated over the convex sets of a primitive (one ellipsoid, or the two end
// ellipses of a cone whose convex hull it is).
struct Bounds {
  dvec4 uv;      // u0, u1, v0, v1
  bool whole;    // reaches behind or grazes the camera plane: the whole tile
  bool visible;  // some part lies in front of the camera
};

// Adds the set with centre c and form G = (xx, yy, zz, xz, yz) to b (see addSet()).
void addSet(inout Bounds b, dvec3 c, double gxx, double gyy, double gzz, double gxz,
            double gyz) {
  double cz = c.z;
  double a2 = cz * cz - gzz;
  if (cz > 0.0 || a2 < 0.0) b.visible = true;
  if (b.whole) return;
  if (!(cz > 0.0) || !(a2 > kGrazing * cz * cz)) {
    b.whole = true;
    return;
  }
  dvec2 u = axisRange(uCamera.x, uCamera.z, c.x, cz, gxx, gxz, gzz, a2);
  dvec2 v = axisRange(uCamera.y, uCamera.w, c.y, cz, gyy, gyz, gzz, a2);
  b.uv = dvec4(min(b.uv.x, u.x), max(b.uv.y, u.y), min(b.uv.z, v.x), max(b.uv.w, v.y));
}

void main() {
  int instance = gl_InstanceID;
  int base = 17 * instance;
  int hypothesis = instance / uPerHypothesis;
  vTileOrigin = ivec2(hypothesis % uColumns, hypothesis / uColumns) * uTileSize;

  dmat3 axes;  // columns: local axes in the camera frame
  for (int j = 0; j < 3; ++j) {
    axes[j] = dvec3(word(base, 3 * j), word(base, 3 * j + 1), word(base, 3 * j + 2));
  }
  dvec3 t = dvec3(word(base, 9), word(base, 10), word(base, 11));
  dvec4 dims = dvec4(word(base, 12), word(base, 13), word(base, 14), word(base, 15));
  uint tail = words[base + 16];
  int type = int(tail & 0xFFu);
  bool caps_inside = ((tail >> 24) & 1u) != 0u;
  bool cylinder = type == 1;
  // A sphere needs no rotation (as on the CPU): its frame is the camera's.
  if (!cylinder && dims.x == dims.y && dims.y == dims.z) axes = dmat3(1.0);

  Bounds b;
  b.uv = dvec4(1e300LF, -1e300LF, 1e300LF, -1e300LF);
  b.whole = false;
  b.visible = false;
  dvec3 scale;
  double zref;
  if (cylinder) {
    // The convex hull of the end ellipses z' = 0 (semi-axes rx, ry) and z' = len (× taper).
    double s0 = dims.x * dims.x, s1 = dims.y * dims.y, t2 = dims.w * dims.w;
    double gxx = s0 * axes[0].x * axes[0].x + s1 * axes[1].x * axes[1].x;
    double gyy = s0 * axes[0].y * axes[0].y + s1 * axes[1].y * axes[1].y;
    double gzz = s0 * axes[0].z * axes[0].z + s1 * axes[1].z * axes[1].z;
    double gxz = s0 * axes[0].x * axes[0].z + s1 * axes[1].x * axes[1].z;
    double gyz = s0 * axes[0].y * axes[0].z + s1 * axes[1].y * axes[1].z;
    addSet(b, t, gxx, gyy, gzz, gxz, gyz);
    addSet(b, t + dims.z * axes[2], gxx * t2, gyy * t2, gzz * t2, gxz * t2, gyz * t2);
    scale = dvec3(dims.x, dims.y, 1.0);
    zref = t.z + 0.5 * dims.z * axes[2].z;
  } else {
    dvec3 s2 = dims.xyz * dims.xyz;
    double gxx = 0.0, gyy = 0.0, gzz = 0.0, gxz = 0.0, gyz = 0.0;
    for (int j = 0; j < 3; ++j) {
      gxx += s2[j] * axes[j].x * axes[j].x;
      gyy += s2[j] * axes[j].y * axes[j].y;
      gzz += s2[j] * axes[j].z * axes[j].z;
      gxz += s2[j] * axes[j].x * axes[j].z;
      gyz += s2[j] * axes[j].y * axes[j].z;
    }
    addSet(b, t, gxx, gyy, gzz, gxz, gyz);
    scale = dims.xyz;
    zref = t.z;
  }

  // Inclusive pixel rectangle within the tile; x1 < x0 when empty.
  double wmax = double(uTileSize.x - 1), hmax = double(uTileSize.y - 1);
  dvec4 rect = dvec4(0.0, -1.0, 0.0, -1.0);  // x0, x1, y0, y1
  if (b.visible && b.whole) {
    rect = dvec4(0.0, wmax, 0.0, hmax);
  } else if (b.visible) {
    double x0 = ceil(b.uv.x - kSlack), x1 = floor(b.uv.y + kSlack);
    double y0 = ceil(b.uv.z - kSlack), y1 = floor(b.uv.w + kSlack);
    if (!(x1 < 0.0 || y1 < 0.0 || x0 > wmax || y0 > hmax || x1 < x0 || y1 < y0)) {
      rect = dvec4(clamp(x0, 0.0, wmax), clamp(x1, 0.0, wmax), clamp(y0, 0.0, hmax),
                   clamp(y1, 0.0, hmax));
    }
  }
  bool empty = rect.y < rect.x;
  double ox = empty ? double(uTileSize.x / 2) : floor(0.5 * (rect.x + rect.y));
  double oy = empty ? double(uTileSize.y / 2) : floor(0.5 * (rect.z + rect.w));

  // Linear forms: scaled local frame y = M (X − t), M = S⁻¹ Rᵀ; ray X = z·d(u, v).
  double ifx = 1.0 / uCamera.x, ify = 1.0 / uCamera.y;
  double dx0 = (ox - uCamera.z) * ifx, dy0 = (oy - uCamera.w) * ify;
  float z0 = float(zref);
  double zd = double(z0);
  dvec3 e;
  for (int i = 0; i < 3; ++i) {
    dvec3 m = axes[i] / scale[i];
    double w0 = m.x * dx0 + m.y * dy0 + m.z;
    double wu = m.x * ifx, wv = m.y * ify;
    e[i] = dot(m, t);
    vW0[i] = float(w0);
    vWu[i] = float(wu);
    vWv[i] = float(wv);
    vQ0[i] = float(zd * w0 - e[i]);
    vQu[i] = float(zd * wu);
    vQv[i] = float(zd * wv);
  }
  int caps = 0;
  if (cylinder) {
    double k = (dims.w - 1.0) / dims.z;
    // The camera is at y = −e in the scaled local frame; outside the double cone when
    // y_x² + y_y² > (1 + k·y_z)² (with a margin, as on the CPU).
    double g = 1.0 - k * e.z;
    double f = e.x * e.x + e.y * e.y - g * g;
    bool outside = f > 1e-6LF * (e.x * e.x + e.y * e.y + g * g);
    caps = !caps_inside ? 1 : (outside ? 2 : 0);
    vShape = vec4(z0, float(k), float(dims.z), float(dims.w * dims.w));
  } else {
    vShape = vec4(z0, 0.0, 0.0, 0.0);
  }
  vKind = ivec4(type, caps, int(ox), int(oy));

  // Corner of the quad (triangle strip 0..3) on the pixel boundaries around the rectangle.
  if (empty) {
    gl_Position = vec4(-2.0, -2.0, 0.0, 1.0);  // degenerate and outside: no fragments
    return;
  }
  vec2 lo = vec2(vTileOrigin) + vec2(rect.xz);
  vec2 hi = vec2(vTileOrigin) + vec2(rect.yw) + 1.0;
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  vec2 window = mix(lo, hi, corner);
  gl_Position = vec4(window / uTargetSize * 2.0 - 1.0, 0.0, 1.0);
}
