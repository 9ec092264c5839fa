#pragma once
// Which display nodes need a tile (DESIGN.md: Router) — never a blind
// broadcast. `screens` and `single`: the node(s) of the view's screen. Cube
// layouts: the nodes with a screen through which some point of the tile's
// sub-frustum (its pixels' rays from the face centre) can be seen from an eye
// anywhere within a radius of the head (gateway.route_margin_m for head motion
// until the next frame, plus half the eye separation). Conservative beyond
// twice that radius from the face centre: it may route a tile that a node then
// does not show, never the reverse. Content nearer than that (0.7 m by
// default) sits among the possible eye positions, where no screen can be
// ruled out; it is judged as if it lay at that distance. Pure, per frame.

#include <map>
#include <optional>
#include <span>
#include <tuple>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "common/math/off_axis.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

// The cull test for one screen: can any point of `hull` be seen through the
// screen from an eye within `radius` of `eye`? False only when it cannot.
bool may_be_seen(const math::ScreenRect& screen, const math::Vec3& eye, double radius, double near,
                 std::span<const math::Vec3> hull);

// The 8 corners (room metres) of the part of a view that a tile covers, between two distances ahead of its eye.
std::array<math::Vec3, 8> tile_hull(const protocol::ViewSpec& view, int x, int y, int w, int h, double nearest, double farthest);

class Router {
public:
    // `views`: the frame's views as rendered (FRAME_BEGIN); `head`: the eyes' midpoint now; `layout`: the
    // one its request was planned with (the running one may have changed since), config.views.layout if none.
    Router(const config::ClusterConfig& config, std::span<const protocol::FrameView> views, const math::Vec3& head,
           std::optional<config::Layout> layout = std::nullopt);

    // Sorted ranks of the nodes that need this tile (colour and depth alike); empty when none does.
    const std::vector<int>& nodes_for(std::uint16_t view_id, int x, int y, int w, int h);
    // Every node of the cluster, for what each of them gets whatever the tiles (views, marks).
    const std::vector<int>& all_nodes() const { return all_nodes_; }

private:
    struct ViewRoute {
        const protocol::ViewSpec* spec = nullptr;
        bool per_tile = false;      // cube faces: decided tile by tile
        std::vector<int> nodes;     // otherwise: these nodes get every tile
    };
    const config::ClusterConfig& config_;
    math::Vec3 head_;
    double radius_;
    std::map<std::uint16_t, ViewRoute> views_;
    std::map<std::tuple<std::uint16_t, int, int, int, int>, std::vector<int>> tiles_;
    std::vector<int> all_nodes_;
    std::vector<int> none_;
};

}  // namespace hrr::gateway
