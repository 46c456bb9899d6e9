// The backend registry: one row per backend, the one table createRenderer() and
// availableRenderers() read. Adding a backend is a folder src/render/<name>/ with its factory
// function, its RendererBackend enumerator, and one row in backend_registry.cpp
// (docs/architecture.md, "Renderer backends").
#pragma once

#include <memory>
#include <string>

#include <handtrack/renderer.hpp>

namespace handtrack::render {

struct BackendRow {
  RendererBackend backend;  ///< the key (never kAuto: "auto" chooses among the rows)
  const char* description;  ///< one line, for --help texts and the docs
  /// Whether this build has the backend; "" if so, else why not and what to do.
  const char* not_built_reason;
  /// Creates it (null when not built); throws RuntimeError when this machine cannot run it
  /// (the GL backend without EGL), InvalidArgument for options it cannot take.
  std::unique_ptr<Renderer> (*create)(const RendererOptions& options);

  bool built() const { return create != nullptr; }
};

/// The rows, in the order availableRenderers() lists them.
const BackendRow* backendRowsBegin();
const BackendRow* backendRowsEnd();

/// The row of `backend`; null for kAuto or a value that is not an enumerator.
const BackendRow* findBackendRow(RendererBackend backend);

}  // namespace handtrack::render
