// The GL backend: batched headless rendering of hypotheses through EGL and OpenGL 4.3+
// (paper Sec. 2.5), with the Eq. 2 compare and the reduction on the GPU.
#pragma once

#include <memory>
#include <string>

#include <handtrack/renderer.hpp>

namespace handtrack::gl {

/// Creates a GL renderer; throws RuntimeError saying what was tried when no EGL display gives
/// an OpenGL 4.3 core context (or HANDTRACK_DISABLE_EGL is set).
std::unique_ptr<Renderer> createGlRenderer(const RendererOptions& options);

/// What createRenderer("auto") decides with: a GL renderer on a hardware GPU, or null and the
/// reason there is none (no hardware EGL device, EGL disabled, a software rasterizer, or the
/// error the GL backend raised).
struct AutoChoice {
  std::unique_ptr<Renderer> renderer;
  std::string reason;
};
AutoChoice createGlRendererIfHardware(const RendererOptions& options);

}  // namespace handtrack::gl
