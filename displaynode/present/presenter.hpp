#pragma once
// Where a node's screens go (DESIGN.md: Presenter). `offscreen`, always built,
// keeps the last image presented on each screen, writes them as
// `<snapshot_dir>/<screen>.png` when the node stops, and hands out copies for
// the status endpoint. `gl` shows screens in windows besides (gl/window_presenter.hpp); PresenterList
// gives each tick's images to both.

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/image/image.hpp"

namespace hrr::displaynode {

class Presenter {
public:
    virtual ~Presenter() = default;
    // Called for every screen of the node once a tick, after the swap barrier. `redrawn` false: the image is
    // the one presented for that screen at the tick before, pixel for pixel (a still head), which a presenter
    // may show again as it kept it, without copying or uploading it again.
    virtual void present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) = 0;
};

class OffscreenPresenter final : public Presenter {
public:
    void present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) override;
    // Safe from any thread.
    std::optional<Image<Rgba8>> last(const std::string& screen) const;
    // One PNG a screen presented; the paths written. Throws std::runtime_error when one cannot be.
    std::vector<std::filesystem::path> write_snapshots(const std::filesystem::path& dir) const;

private:
    mutable std::mutex mutex_;
    std::map<std::string, Image<Rgba8>> last_;
};

// Each image to every presenter of the list, in its order.
class PresenterList final : public Presenter {
public:
    explicit PresenterList(std::vector<Presenter*> presenters) : presenters_(std::move(presenters)) {}
    void present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) override {
        for (Presenter* p : presenters_) p->present(screen, image, redrawn);
    }

private:
    std::vector<Presenter*> presenters_;
};

}  // namespace hrr::displaynode
