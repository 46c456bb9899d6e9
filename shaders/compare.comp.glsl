#version 430 core
// The pixel-wise compare of Eq. 2 and its reduction (GL backend): one work group per
// hypothesis of the pass sums, over its tile of the render target,
//   min(|o_d − r_d|, d_M),  o_s ∧ r_m,  o_s ∨ r_m
// with r_m = covered ∧ (o_d = 0 ∨ |o_d − r_d| < d_m), and writes the three sums of its
// hypothesis, all that is read back. Each invocation accumulates a strided share of the
// pixels, then the work group adds the shares in shared memory (a fixed tree, so the sums do
// not depend on timing).

layout(local_size_x = 256) in;

layout(binding = 0) uniform sampler2D uRendered;     // R32F linear depth, 0 = no surface
layout(binding = 1) uniform sampler2D uObservation;  // RG32F: o_d (0 = missing), o_s (0 / 1)

struct Sums {
  float depth;
  uint both;
  uint either;
  uint unused;
};
layout(std430, binding = 1) writeonly buffer Results { Sums sums[]; };

uniform ivec2 uTileSize;
uniform int uColumns;
uniform int uFirstResult;  // index in sums[] of this pass' first hypothesis
uniform float uDm;         // d_m
uniform float uDM;         // d_M

shared float sDepth[256];
shared uint sBoth[256];
shared uint sEither[256];

void main() {
  int hypothesis = int(gl_WorkGroupID.x);
  uint lane = gl_LocalInvocationID.x;
  ivec2 origin = ivec2(hypothesis % uColumns, hypothesis / uColumns) * uTileSize;
  int pixels = uTileSize.x * uTileSize.y;
  float depth = 0.0;
  uint both = 0u, either = 0u;
  for (int i = int(lane); i < pixels; i += 256) {
    ivec2 p = ivec2(i % uTileSize.x, i / uTileSize.x);
    float rd = texelFetch(uRendered, origin + p, 0).r;
    vec2 o = texelFetch(uObservation, p, 0).rg;
    float diff = abs(o.x - rd);
    depth += min(diff, uDM);
    bool match = rd > 0.0 && (o.x == 0.0 || diff < uDm);
    bool skin = o.y > 0.0;
    both += (skin && match) ? 1u : 0u;
    either += (skin || match) ? 1u : 0u;
  }
  sDepth[lane] = depth;
  sBoth[lane] = both;
  sEither[lane] = either;
  memoryBarrierShared();
  barrier();
  for (uint stride = 128u; stride > 0u; stride >>= 1) {
    if (lane < stride) {
      sDepth[lane] += sDepth[lane + stride];
      sBoth[lane] += sBoth[lane + stride];
      sEither[lane] += sEither[lane + stride];
    }
    memoryBarrierShared();
    barrier();
  }
  if (lane == 0u) {
    sums[uFirstResult + hypothesis] = Sums(sDepth[0], sBoth[0], sEither[0], 0u);
  }
}
