#include "displaynode/presenter.hpp"

#include <algorithm>

#include "common/image/png_writer.hpp"

namespace hrr::displaynode {

void OffscreenPresenter::present(const std::string& screen, ImageView<const Rgba8> image) {
    Image<Rgba8> copy(image.width, image.height);
    for (int y = 0; y < image.height; ++y) std::copy_n(image.row(y), image.width, copy.view().row(y));
    std::lock_guard lock(mutex_);
    last_[screen] = std::move(copy);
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
