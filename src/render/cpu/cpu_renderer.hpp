// The CPU backend: multi-threaded analytic ray casting of the model's quadrics with exact
// screen-rectangle culling and SIMD pixel kernels chosen at run time.
#pragma once

#include <memory>
#include <string>

#include <handtrack/renderer.hpp>

namespace handtrack::cpu {

/// Instruction sets the kernels were built for and this CPU runs, best first ("avx512", ...).
std::string supportedIsas();

std::unique_ptr<Renderer> createCpuRenderer(const RendererOptions& options);

}  // namespace handtrack::cpu
