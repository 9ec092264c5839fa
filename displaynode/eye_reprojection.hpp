#pragma once
// Where a node's eye gets the remote's views drawn (DESIGN.md: the agent): by the CPU reference
// (Reprojector, on the node's pool; display.backend `offscreen`) or by the GPU (gl/gl_eye_reprojection.hpp;
// `gl`). Either way the eye's colour and depth end up in the target's images, for the local layer, the
// presenter and the status page.

#include <span>

#include "common/concurrency/thread_pool.hpp"
#include "displaynode/reprojection.hpp"

namespace hrr::displaynode {

class EyeReprojection {
public:
    virtual ~EyeReprojection() = default;
    // The target cleared to `background` and the far depth, then every view drawn into it with `splat`.
    virtual void draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) = 0;
};

class CpuEyeReprojection final : public EyeReprojection {
public:
    explicit CpuEyeReprojection(ThreadPool& pool) : pool_(pool), reprojector_(pool) {}
    void draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) override;

private:
    ThreadPool& pool_;
    Reprojector reprojector_;
};

}  // namespace hrr::displaynode
