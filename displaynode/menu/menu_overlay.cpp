#include "displaynode/menu/menu_overlay.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "views/depth_convention.hpp"
#include "views/menu_panel.hpp"

namespace hrr::displaynode {

using views::MenuPanel;

namespace {

using Mat3 = std::array<double, 9>;  // row-major

std::optional<Mat3> inverse3(const Mat3& m) {
    const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (!std::isfinite(det) || std::abs(det) < 1e-300) return std::nullopt;
    const double d = 1.0 / det;
    return Mat3{(m[4] * m[8] - m[5] * m[7]) * d, (m[2] * m[7] - m[1] * m[8]) * d, (m[1] * m[5] - m[2] * m[4]) * d,
                (m[5] * m[6] - m[3] * m[8]) * d, (m[0] * m[8] - m[2] * m[6]) * d, (m[2] * m[3] - m[0] * m[5]) * d,
                (m[3] * m[7] - m[4] * m[6]) * d, (m[1] * m[6] - m[0] * m[7]) * d, (m[0] * m[4] - m[1] * m[3]) * d};
}

Rgba8 bilinear(const Image<Rgba8>& t, double u, double v) {
    const double x = u - 0.5, y = v - 0.5;
    const int x0 = std::clamp(int(std::floor(x)), 0, t.width() - 1), y0 = std::clamp(int(std::floor(y)), 0, t.height() - 1);
    const int x1 = std::min(x0 + 1, t.width() - 1), y1 = std::min(y0 + 1, t.height() - 1);
    const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
    const auto mix = [&](auto channel) {
        const double top = channel(t.at(x0, y0)) * (1 - fx) + channel(t.at(x1, y0)) * fx;
        const double bottom = channel(t.at(x0, y1)) * (1 - fx) + channel(t.at(x1, y1)) * fx;
        return std::uint8_t(std::lround(top * (1 - fy) + bottom * fy));
    };
    return {mix([](Rgba8 p) { return double(p.r); }), mix([](Rgba8 p) { return double(p.g); }), mix([](Rgba8 p) { return double(p.b); }),
            mix([](Rgba8 p) { return double(p.a); })};
}

}  // namespace

std::size_t draw_menu(ImageView<Rgba8> image, const protocol::ViewSpec& eye, const protocol::cluster::MenuShown& menu, const Image<Rgba8>& panel) {
    if (image.pixel_count() == 0 || panel.width() == 0 || panel.height() == 0) return 0;
    // Panel (x, y) → clip (x, y, w): the columns x, y and origin of P · V · panel_to_room, rows x, y and w.
    const math::Mat4 m = math::multiply(math::multiply(eye.projection, eye.view), menu.panel_to_room);
    if (!math::all_finite(m)) return 0;
    const Mat3 h{math::at(m, 0, 0), math::at(m, 0, 1), math::at(m, 0, 3), math::at(m, 1, 0), math::at(m, 1, 1),
                 math::at(m, 1, 3), math::at(m, 3, 0), math::at(m, 3, 1), math::at(m, 3, 3)};
    const auto back = inverse3(h);
    if (!back) return 0;  // the eye in the panel's plane
    const double half_w = MenuPanel::width_m / 2, half_h = MenuPanel::height_m(menu.entries.size()) / 2;
    // The pixels to look at: the corners' bounding box when all are ahead of the eye, else the whole image.
    int x_lo = 0, x_hi = image.width, y_lo = 0, y_hi = image.height;
    double wx_min = 1e300, wx_max = -1e300, wy_min = 1e300, wy_max = -1e300;
    bool ahead = true;
    for (const auto& [x, y] : {std::pair{-half_w, -half_h}, {half_w, -half_h}, {half_w, half_h}, {-half_w, half_h}}) {
        const double cx = h[0] * x + h[1] * y + h[2], cy = h[3] * x + h[4] * y + h[5], cw = h[6] * x + h[7] * y + h[8];
        if (!(cw > 0)) {
            ahead = false;
            break;
        }
        const double wx = views::window_x(cx / cw, image.width), wy = views::window_y(cy / cw, image.height);
        wx_min = std::min(wx_min, wx), wx_max = std::max(wx_max, wx), wy_min = std::min(wy_min, wy), wy_max = std::max(wy_max, wy);
    }
    if (ahead) {
        if (wx_max < 0 || wy_max < 0 || wx_min > image.width || wy_min > image.height) return 0;
        // In double before int: a corner near the eye's plane lands far beyond any int.
        const auto within = [](double v, int size) { return int(std::clamp(v, 0.0, double(size))); };
        x_lo = within(std::floor(wx_min), image.width), x_hi = within(std::ceil(wx_max) + 1, image.width);
        y_lo = within(std::floor(wy_min), image.height), y_hi = within(std::ceil(wy_max) + 1, image.height);
    }
    const Mat3& b = *back;
    const double u_scale = panel.width() / (2 * half_w), v_scale = panel.height() / (2 * half_h);
    constexpr double cursor_m = 0.006;
    constexpr Rgba8 cursor_color{255, 150, 50, 255};
    std::size_t drawn = 0;
    for (int py = y_lo; py < y_hi; ++py) {
        const double ny = views::ndc_y(py + 0.5, image.height);
        for (int px = x_lo; px < x_hi; ++px) {
            const double nx = views::ndc_x(px + 0.5, image.width);
            const double qx = b[0] * nx + b[1] * ny + b[2], qy = b[3] * nx + b[4] * ny + b[5], qw = b[6] * nx + b[7] * ny + b[8];
            if (qw == 0) continue;
            const double x = qx / qw, y = qy / qw;
            if (std::abs(x) > half_w || std::abs(y) > half_h) continue;
            if (!(h[6] * x + h[7] * y + h[8] > 0)) continue;  // behind the eye
            Rgba8 texel = bilinear(panel, (x + half_w) * u_scale, (half_h - y) * v_scale);
            if (menu.cursor && std::hypot(x - (*menu.cursor)[0], y - (*menu.cursor)[1]) < cursor_m) texel = cursor_color;
            Rgba8& p = image.at(px, py);
            p = blended(texel, texel.a, p);
            ++drawn;
        }
    }
    return drawn;
}

}  // namespace hrr::displaynode
