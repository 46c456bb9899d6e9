#version 430 core
// Vertex stage of the mesh geometry (GL backend, RendererOptions::gl_geometry = "meshes"): the
// paper's instanced unit primitives (Sec. 2.5). Each vertex of a unit sphere or unit cylinder
// mesh (a storage buffer, fetched by gl_VertexID of an indexed draw) is scaled by its instance's
// dimensions, posed by its rotation and translation, and projected by the tile camera into the
// hypothesis' tile of the render target; four clip planes keep it inside that tile. The
// fragment stage writes the interpolated camera-frame depth (exact for the polygon's plane).
//
// Instances are the raw PrimitiveInstance array of the pass (17 words each, see
// include/handtrack/primitive.hpp); uLists holds the indices of the pass' instances of one type
// (ellipsoids for the sphere draw, cylinders for the cylinder draw) from uListBase on.

layout(std430, binding = 0) readonly buffer Instances { uint words[]; };
layout(std430, binding = 2) readonly buffer Lists { uint ids[]; };
layout(std430, binding = 3) readonly buffer Mesh { vec4 vertices[]; };  // x, y, z (t), unused

uniform vec4 uCamera;        // fx, fy, cx, cy of the tile camera
uniform ivec2 uTileSize;     // tile width, height (pixels)
uniform int uPerHypothesis;  // instances per hypothesis
uniform int uColumns;        // tiles per row of the render target
uniform vec2 uTargetSize;    // render target width, height (pixels)
uniform int uListBase;       // first index in ids[] of this draw

out gl_PerVertex {
  vec4 gl_Position;
  float gl_ClipDistance[4];
};
out float vZ;

float word(int base, int i) { return uintBitsToFloat(words[base + i]); }

void main() {
  int instance = int(ids[uListBase + gl_InstanceID]);
  int base = 17 * instance;
  int hypothesis = instance / uPerHypothesis;
  vec2 origin = vec2(ivec2(hypothesis % uColumns, hypothesis / uColumns) * uTileSize);

  mat3 axes;  // columns: local axes in the camera frame
  for (int j = 0; j < 3; ++j) {
    axes[j] = vec3(word(base, 3 * j), word(base, 3 * j + 1), word(base, 3 * j + 2));
  }
  vec3 t = vec3(word(base, 9), word(base, 10), word(base, 11));
  vec4 dims = vec4(word(base, 12), word(base, 13), word(base, 14), word(base, 15));
  bool cylinder = (words[base + 16] & 0xFFu) == 1u;

  vec4 m = vertices[gl_VertexID];
  vec3 local;
  if (cylinder) {
    float s = mix(1.0, dims.w, m.z);  // the taper along the axis
    local = vec3(m.x * dims.x * s, m.y * dims.y * s, m.z * dims.z);
  } else {
    local = m.xyz * dims.xyz;
  }
  vec3 X = axes * local + t;

  // Tile pixel (u, v) is the ray through u = fx·X/Z + cx; its centre lies at window
  // origin + u + 0.5. pu, pv are u·Z and v·Z, linear in X, so the clip planes are exact.
  float pu = uCamera.x * X.x + uCamera.z * X.z;
  float pv = uCamera.y * X.y + uCamera.w * X.z;
  // mm: depth range of the depth test (32-bit float depth: ~0.002 mm steps at 0.5 m)
  const float n = 10.0, f = 1.0e5;
  gl_Position = vec4(2.0 * (pu + (origin.x + 0.5) * X.z) / uTargetSize.x - X.z,
                     2.0 * (pv + (origin.y + 0.5) * X.z) / uTargetSize.y - X.z,
                     (f + n) / (f - n) * X.z - 2.0 * f * n / (f - n), X.z);
  gl_ClipDistance[0] = pu + 0.5 * X.z;
  gl_ClipDistance[1] = (float(uTileSize.x) - 0.5) * X.z - pu;
  gl_ClipDistance[2] = pv + 0.5 * X.z;
  gl_ClipDistance[3] = (float(uTileSize.y) - 0.5) * X.z - pv;
  vZ = X.z;
}
