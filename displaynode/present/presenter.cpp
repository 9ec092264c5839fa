#include "displaynode/present/presenter.hpp"

#include <algorithm>

#include "common/image/png_writer.hpp"

namespace hrr::displaynode {

// Into the image kept from the last tick: a new one each tick would be megabytes of fresh pages, each
// faulted in, at the local rate. Not at all where it is that image again.
void OffscreenPresenter::present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) {
    std::lock_guard lock(mutex_);
    Image<Rgba8>& kept = last_[screen];
    if (!redrawn && kept.width() == image.width && kept.height() == image.height) return;
    if (kept.width() != image.width || kept.height() != image.height) kept = Image<Rgba8>(image.width, image.height);
    for (int y = 0; y < image.height; ++y) std::copy_n(image.row(y), image.width, kept.view().row(y));
}

std::optional<Image<Rgba8>> OffscreenPresenter::last(const std::string& screen) const {
    std::lock_guard lock(mutex_);
    const auto it = last_.find(screen);
    if (it == last_.end()) return std::nullopt;
    return it->second;
}

std::vector<std::filesystem::path> OffscreenPresenter::write_snapshots(const std::filesystem::path& dir) const {
    std::lock_guard lock(mutex_);
    std::vector<std::filesystem::path> written;
    if (last_.empty()) return written;
    std::filesystem::create_directories(dir);
    for (const auto& [screen, image] : last_) {
        const auto path = dir / (screen + ".png");
        write_png(path, image.view());
        written.push_back(path);
    }
    return written;
}

}  // namespace hrr::displaynode
