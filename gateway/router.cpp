#include "gateway/router.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "views/view_planner.hpp"

namespace hrr::gateway {

using namespace math;

namespace {

// Every point of `hull` on the outer side of the edge line a→b for every eye in the ball:
// in the cross-section through the edge, outside both tangent planes from the edge to the ball.
bool outside_edge(const Vec3& a, const Vec3& b, const Vec3& inward_point, const Vec3& eye, double radius, std::span<const Vec3> hull) {
    const Vec3 u = unit(b - a);
    const Vec3 to_eye = eye - a;
    const Vec3 w = to_eye - dot(to_eye, u) * u;  // from the edge line to the eye, perpendicular to it
    const double h = norm(w);
    if (h <= radius) return false;  // an eye could sit on the edge line: nothing is culled by it
    Vec3 inward = unit(cross(u, w));
    if (dot(inward_point - a, inward) < 0) inward = -1.0 * inward;
    const double sin_a = radius / h, cos_a = std::sqrt(1 - sin_a * sin_a);
    const Vec3 w_hat = (1.0 / h) * w;
    const Vec3 n1 = cos_a * inward + sin_a * w_hat, n2 = cos_a * inward - sin_a * w_hat;
    return std::all_of(hull.begin(), hull.end(), [&](const Vec3& x) { return dot(x - a, n1) < 0 && dot(x - a, n2) < 0; });
}

}  // namespace

bool may_be_seen(const ScreenRect& s, const Vec3& eye, double radius, double near, std::span<const Vec3> hull) {
    const Vec3 n = s.normal();
    // Behind every eye (and its near plane): cannot be drawn on this screen.
    if (std::all_of(hull.begin(), hull.end(), [&](const Vec3& x) { return dot(x - eye, -1.0 * n) < near - radius; })) return false;
    const Vec3 bl = s.bottom_left, br = s.bottom_right, tl = s.top_left, tr = s.top_right(), c = s.centre();
    for (const auto& [a, b] : {std::pair{bl, br}, {br, tr}, {tr, tl}, {tl, bl}})
        if (outside_edge(a, b, c, eye, radius, hull)) return false;
    return true;
}

std::array<Vec3, 8> tile_hull(const protocol::ViewSpec& v, int x, int y, int w, int h, double nearest, double farthest) {
    const auto clip_to_room = inverse(multiply(v.projection, v.view));
    std::array<Vec3, 8> out{};
    if (!clip_to_room) return out;
    // NDC z of a point `distance` ahead of the view's eye, whatever its depth convention and range.
    auto ndc_z = [&](double distance) {
        const Vec4 clip = transform(v.projection, {0, 0, -distance, 1});
        return clip[2] / clip[3];
    };
    const double x0 = 2.0 * x / v.width - 1, x1 = 2.0 * (x + w) / v.width - 1;
    const double y0 = 1 - 2.0 * (y + h) / v.height, y1 = 1 - 2.0 * y / v.height;  // rows run top to bottom
    std::size_t i = 0;
    for (double z : {ndc_z(nearest), ndc_z(farthest)})
        for (double px : {x0, x1})
            for (double py : {y0, y1}) {
                const Vec4 p = transform(*clip_to_room, {px, py, z, 1});
                out[i++] = {p[0] / p[3], p[1] / p[3], p[2] / p[3]};
            }
    return out;
}

Router::Router(const config::ClusterConfig& config, std::span<const protocol::FrameView> views, const Vec3& head,
               std::optional<config::Layout> layout)
    : config_(config), head_(head), radius_(config.gateway.route_margin_m + 0.5 * config.display.eye_separation_m) {
    std::set<int> ranks;
    for (const auto& n : config.nodes) ranks.insert(n.rank);
    all_nodes_.assign(ranks.begin(), ranks.end());
    const auto screen_of = views::screens_by_view_id(config);
    for (const protocol::FrameView& fv : views) {
        ViewRoute route;
        route.spec = &fv.spec;
        switch (layout.value_or(config.views.layout)) {
            case config::Layout::screens:
                if (fv.spec.view_id < screen_of.size()) route.nodes = {config.screens[std::size_t(screen_of[fv.spec.view_id])].node};
                break;
            case config::Layout::single: route.nodes = all_nodes_; break;  // one view for every screen
            default: route.per_tile = true; break;
        }
        views_[fv.spec.view_id] = std::move(route);
    }
}

const std::vector<int>& Router::nodes_for(std::uint16_t view_id, int x, int y, int w, int h) {
    const auto view = views_.find(view_id);
    if (view == views_.end()) return none_;
    if (!view->second.per_tile) return view->second.nodes;
    const auto key = std::tuple{view_id, x, y, w, h};
    if (const auto known = tiles_.find(key); known != tiles_.end()) return known->second;
    // Content nearer than twice the radius could lie beside any eye of the ball and so on any screen:
    // the routing judges what lies beyond (see the header).
    const auto hull = tile_hull(*view->second.spec, x, y, w, h, std::max(config_.views.near_m, 2 * radius_), config_.views.far_m);
    std::set<int> nodes;
    for (const config::ScreenConfig& s : config_.screens)
        if (!nodes.count(s.node) && may_be_seen({s.bottom_left, s.bottom_right, s.top_left}, head_, radius_, config_.views.near_m, hull))
            nodes.insert(s.node);
    return tiles_[key] = std::vector<int>(nodes.begin(), nodes.end());
}

}  // namespace hrr::gateway
