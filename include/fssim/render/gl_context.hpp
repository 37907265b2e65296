#pragma once
/// @file gl_context.hpp
/// @brief The OpenGL context for offscreen renders: OSMesa (Mesa's software rasteriser), so
/// renders need no X server and no GPU. One context per run, shared by every fssim::Renderer;
/// it is current on the thread that created it, and all rendering must happen on that thread.

#include <memory>

namespace fssim {

/// RAII owner of the process's OSMesa context. Not copyable or movable.
class OffscreenGl {
 public:
  /// The context of this run: created on the first call, shared while anyone holds it.
  /// Throws std::runtime_error with a clear message when OSMesa cannot create a context.
  static std::shared_ptr<OffscreenGl> shared();

  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  /// Makes the context current on the calling thread (it already is after creation).
  void makeCurrent();
  /// "llvmpipe (LLVM 15.0.6, 256 bits)" and the like: the GL renderer string.
  const char* rendererName() const;

 private:
  OffscreenGl();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fssim
