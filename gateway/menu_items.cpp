#include "gateway/menu_items.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "protocol/cluster_messages.hpp"
#include "protocol/parameter_rules.hpp"

namespace hrr::gateway {

using protocol::ParameterKind;
using Shape = config::ParameterSetting::Shape;

namespace {

std::string figure(double v, ParameterKind kind) { return kind == ParameterKind::integer ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v); }

void add_parameter(const protocol::ParameterInfo& p, std::vector<MenuItem>& items) {
    const std::string label = p.label.empty() ? p.name : p.label;
    const std::string action = "parameter:" + p.name + ":";
    switch (p.kind) {
        case ParameterKind::boolean: items.push_back({label, action + "toggle", true, p.value[0] != 0}); break;
        case ParameterKind::integer:
        case ParameterKind::floating:
            items.push_back({fmt::format("{}: {}  (less)", label, figure(p.value[0], p.kind)), action + "down"});
            items.push_back({fmt::format("{}: {}  (more)", label, figure(p.value[0], p.kind)), action + "up"});
            break;
        case ParameterKind::choice: {
            const auto labels = protocol::choice_labels(p);
            const auto index = std::size_t(std::max(0.0, p.value[0]));
            items.push_back({fmt::format("{}: {}", label, index < labels.size() ? labels[index] : "?"), action + "next"});
            break;
        }
        case ParameterKind::plane: {
            const bool set = p.value != protocol::ParameterValue{};
            items.push_back({fmt::format("{}: {}", label, set ? "set (clear it)" : "none"), action + "clear", true, set});
            break;
        }
    }
}

}  // namespace

std::vector<MenuItem> menu_items(const MenuSources& s) {
    std::vector<MenuItem> items;
    items.push_back(s.playing ? MenuItem{"Pause", "pause"} : MenuItem{"Play", "play"});
    items.push_back({"Previous timestep", "previous"});
    items.push_back({"Next timestep", "next"});
    std::vector<MenuItem> tail;
    tail.push_back({std::string("Layout: ") + config::to_string(s.layout), "layout"});
    if (s.refresh) tail.push_back({"Refresh now (lossless)", "refresh"});
    tail.push_back({"Reset navigation", "reset_navigation"});
    tail.push_back({"Close menu", "close"});
    std::vector<MenuItem> middle;
    for (const protocol::VariantInfo& v : s.variants) middle.push_back({"Show " + v.name, "variant:" + v.name, true, v.visible});
    for (const protocol::ParameterInfo& p : s.parameters) add_parameter(p, middle);
    const std::size_t room = max_menu_rows - items.size() - tail.size();
    if (middle.size() <= room) {
        items.insert(items.end(), middle.begin(), middle.end());
    } else {
        const std::size_t per_page = room - 1, pages = (middle.size() + per_page - 1) / per_page, page = s.page % pages;
        const auto from = middle.begin() + std::ptrdiff_t(page * per_page);
        items.insert(items.end(), from, from + std::ptrdiff_t(std::min(per_page, middle.size() - page * per_page)));
        items.push_back({fmt::format("More (page {} of {})", page + 1, pages), "page"});
    }
    items.insert(items.end(), tail.begin(), tail.end());
    for (MenuItem& item : items) item.label = protocol::cluster::menu_text(item.label);
    return items;
}

std::string menu_title(const MenuSources& s) {
    return protocol::cluster::menu_text(fmt::format("Timestep {} of {}{}", s.timestep + 1, std::max<std::uint32_t>(1, s.timestep_count),
                                                    s.playing ? ", playing" : ""));
}

config::Layout next_layout(config::Layout layout) {
    switch (layout) {
        case config::Layout::screens: return config::Layout::cubemap6;
        case config::Layout::cubemap6: return config::Layout::cubemap5;
        case config::Layout::cubemap5: return config::Layout::cubemap1_4_4;
        case config::Layout::cubemap1_4_4: return config::Layout::single;
        case config::Layout::single: break;
    }
    return config::Layout::screens;
}

std::optional<config::ParameterSetting> parameter_step(const protocol::ParameterInfo& p, std::string_view op) {
    const double v = p.value[0];
    switch (p.kind) {
        case ParameterKind::boolean:
            if (op == "toggle") return config::ParameterSetting{Shape::boolean, {v != 0 ? 0.0 : 1.0, 0, 0, 0}};
            break;
        case ParameterKind::integer:
        case ParameterKind::floating: {
            if (op != "down" && op != "up") break;
            double step = (p.max - p.min) / 10;
            if (p.kind == ParameterKind::integer) step = std::max(1.0, std::round(step));
            if (!(step > 0) || !std::isfinite(step)) return std::nullopt;
            const double next = std::clamp(v + (op == "up" ? step : -step), p.min, p.max);
            return config::ParameterSetting{Shape::number, {next, 0, 0, 0}};
        }
        case ParameterKind::choice: {
            if (op != "next") break;
            const auto count = double(protocol::choice_labels(p).size());
            if (count < 1) return std::nullopt;
            return config::ParameterSetting{Shape::number, {std::fmod(std::max(0.0, v) + 1, count), 0, 0, 0}};
        }
        case ParameterKind::plane:
            if (op == "clear") return config::ParameterSetting{Shape::plane, {0, 0, 0, 0}};
            break;
    }
    return std::nullopt;
}

}  // namespace hrr::gateway
