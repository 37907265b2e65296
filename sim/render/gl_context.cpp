#include "fssim/render/gl_context.hpp"

#include <GL/osmesa.h>

#include <array>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace fssim {

namespace {
// Size of OSMesa's own (window) colour buffer. MuJoCo draws into its offscreen framebuffer
// object, sized by the model, so this buffer only has to exist.
constexpr int kWindowSize = 64;
}  // namespace

struct OffscreenGl::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> window;
};

OffscreenGl::OffscreenGl() : impl_(std::make_unique<Impl>()) {
  // RGBA, 24-bit depth, 8-bit stencil, no accumulation buffer: what MuJoCo's renderer needs.
  const std::array<int, 11> attribs{OSMESA_FORMAT,
                                    OSMESA_RGBA,
                                    OSMESA_DEPTH_BITS,
                                    24,
                                    OSMESA_STENCIL_BITS,
                                    8,
                                    OSMESA_ACCUM_BITS,
                                    0,
                                    OSMESA_PROFILE,
                                    OSMESA_COMPAT_PROFILE,
                                    0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs.data(), nullptr);
  if (!impl_->ctx) impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!impl_->ctx)
    throw std::runtime_error(
        "OSMesa could not create an OpenGL context for offscreen rendering (is Mesa's "
        "libosmesa6 installed? scripts/install-deps.sh installs it)");
  impl_->window.assign(static_cast<std::size_t>(kWindowSize) * kWindowSize * 4, 0);
  makeCurrent();
}

OffscreenGl::~OffscreenGl() {
  if (impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

void OffscreenGl::makeCurrent() {
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->window.data(), GL_UNSIGNED_BYTE, kWindowSize,
                         kWindowSize))
    throw std::runtime_error("OSMesaMakeCurrent failed: cannot use the offscreen GL context");
}

const char* OffscreenGl::rendererName() const {
  return reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}

std::shared_ptr<OffscreenGl> OffscreenGl::shared() {
  static std::mutex mu;
  static std::weak_ptr<OffscreenGl> current;
  std::lock_guard<std::mutex> lock(mu);
  if (auto gl = current.lock()) return gl;
  std::shared_ptr<OffscreenGl> gl(new OffscreenGl());
  current = gl;
  return gl;
}

}  // namespace fssim
