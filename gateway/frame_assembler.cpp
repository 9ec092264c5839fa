#include "gateway/frame_assembler.hpp"

namespace hrr::gateway {

std::uint64_t FrameAssembler::begin(const protocol::FrameBegin& b) {
    if (open_) link_lost();
    ++counters_.received;
    open_ = Open{next_number_, b.frame_id, b.request_id, 0};
    return open_->number;
}

std::optional<std::uint64_t> FrameAssembler::tile(const protocol::Tile& t) {
    if (!open_ || t.frame_id != open_->remote_id) return std::nullopt;
    ++counters_.tiles;
    if (t.tile_flags != 0) ++counters_.tiles_flagged;
    ++open_->tiles;
    return open_->number;
}

std::optional<CompletedFrame> FrameAssembler::end(const protocol::FrameEnd& e) {
    if (!open_ || e.frame_id != open_->remote_id) return std::nullopt;
    CompletedFrame done{open_->number, e, open_->request_id, open_->tiles};
    open_.reset();
    ++counters_.complete;
    ++next_number_;
    return done;
}

std::optional<std::uint64_t> FrameAssembler::link_lost() {
    if (!open_) return std::nullopt;
    const std::uint64_t number = open_->number;
    open_.reset();
    ++counters_.cut_off;
    return number;
}

}  // namespace hrr::gateway
