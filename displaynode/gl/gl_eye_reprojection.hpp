#pragma once
// display.backend `gl`: a node's eyes reprojected on the GPU (GlReprojector) in a headless context of its
// own, the local layer drawn into the same target with the same depth test, and read back into the eye's
// images, where the presenter and the status page take them as from the CPU. A frame's views are uploaded
// once, at its first eye, into a texture array that every eye of every tick draws from until the nodes
// agree on the next frame. Made and used on the node's one drawing thread.

#include <memory>
#include <string>

#include "displaynode/eye_reprojection.hpp"
#include "displaynode/gl/gl_reprojector.hpp"
#include "displaynode/gl/headless_gl.hpp"

namespace hrr::displaynode::gl {

class GlEyeReprojection final : public EyeReprojection {
public:
    // Throws std::runtime_error where no context can be made or a shader does not build. With a pool, the
    // copy of a frame's views into the GPU's pixel buffers runs on it.
    explicit GlEyeReprojection(ThreadPool* pool = nullptr) : pool_(pool) {}
    void draw(const EyeContent& content, ReprojectionTarget& target) override;
    std::string renderer() const { return context_.renderer(); }
    std::size_t frames_uploaded() const { return frames_uploaded_; }

private:
    ThreadPool* pool_;
    HeadlessGl context_;
    GlReprojector gpu_;
    std::shared_ptr<const DecodedFrame> uploaded_;  // whose views the GPU's layers hold
    std::size_t frames_uploaded_ = 0;
};

}  // namespace hrr::displaynode::gl
