// The renderer configurations the renderer tests run over, from the backend registry
// (availableRenderers()): the CPU backend with each instruction set this machine runs
// ("portable" included), the reference backend, and the GL backend where it starts here
// (built, and EGL not disabled by HANDTRACK_DISABLE_EGL=1; llvmpipe counts). One list, so a new
// backend or kernel is tested by every parameterised renderer test at once.
#pragma once

#include <string>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack::test {

struct RendererConfig {
  RendererOptions options;
  std::string label;  ///< "cpu_avx2", "reference", "gl": a gtest parameter name

  bool is(RendererBackend b) const { return options.backend == b; }
  /// Backends that compute the closed forms to float rounding (all but GL's rasteriser).
  double analyticTolerance() const { return is(RendererBackend::kGl) ? 0.5 : 1e-3; }
};

/// Every configuration this build and machine runs; computed once.
inline const std::vector<RendererConfig>& rendererConfigs() {
  static const std::vector<RendererConfig> configs = [] {
    std::vector<RendererConfig> out;
    for (const std::string& name : availableRenderers()) {
      RendererConfig c;
      c.options.backend = parseRendererBackend(name);
      if (c.is(RendererBackend::kCpu)) {
        for (const CpuIsa isa :
             {CpuIsa::kAvx512, CpuIsa::kAvx2, CpuIsa::kSse2, CpuIsa::kPortable}) {
          c.options.cpu_isa = isa;
          try {
            static_cast<void>(createRenderer(c.options));
          } catch (const RuntimeError&) {
            continue;  // not on this CPU
          }
          c.label = name + "_" + toString(isa);
          out.push_back(c);
        }
        continue;
      }
      try {
        static_cast<void>(createRenderer(c.options));
      } catch (const RuntimeError&) {
        continue;  // built, but not running here (GL without EGL)
      }
      c.label = name;
      out.push_back(c);
    }
    return out;
  }();
  return configs;
}

/// Only the CPU backend's configurations (one per instruction set).
inline std::vector<RendererConfig> cpuConfigs() {
  std::vector<RendererConfig> out;
  for (const RendererConfig& c : rendererConfigs()) {
    if (c.is(RendererBackend::kCpu)) out.push_back(c);
  }
  return out;
}

}  // namespace handtrack::test
