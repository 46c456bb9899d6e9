// The reference backend: deliberately naive, for tests and benchmark ratios.
#pragma once

#include <memory>

#include <handtrack/renderer.hpp>

namespace handtrack::reference {

/// The deliberately naive reference backend: scalar, every pixel against every primitive, no
/// culling, double-precision sums. Slow; for tests and benchmark ratios.
std::unique_ptr<Renderer> createReferenceRenderer(const RendererOptions& options);

}  // namespace handtrack::reference
