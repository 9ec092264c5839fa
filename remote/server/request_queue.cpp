#include "remote/server/request_queue.hpp"

namespace hrr::remote {

void RequestQueue::push(protocol::ViewRequest request, std::uint64_t generation) {
    {
        std::lock_guard lock(mutex_);
        if (pending_) ++spoiled_;
        pending_ = std::move(request);
        pending_generation_ = generation;
    }
    ready_.notify_one();
}

void RequestQueue::reset() {
    std::lock_guard lock(mutex_);
    pending_.reset();
    pending_generation_ = 0;
    settings_ = protocol::CodecSettings{};
    lights_.clear();
    timestep_ = 0;
    variant_changes_.clear();
    parameter_changes_.clear();
}

void RequestQueue::set_settings(const protocol::CodecSettings& settings) {
    std::lock_guard lock(mutex_);
    settings_ = settings;
}

void RequestQueue::set_lights(std::vector<protocol::Light> lights) {
    std::lock_guard lock(mutex_);
    lights_ = std::move(lights);
}

void RequestQueue::set_timestep(std::int32_t timestep) {
    std::lock_guard lock(mutex_);
    timestep_ = timestep;
}

void RequestQueue::set_variant(std::string name, bool visible) {
    std::lock_guard lock(mutex_);
    // The last word per variant is all that matters: the list stays as short as the scene's variants.
    for (auto& [n, v] : variant_changes_)
        if (n == name) {
            v = visible;
            return;
        }
    variant_changes_.emplace_back(std::move(name), visible);
}

void RequestQueue::set_parameter(const protocol::Parameter& parameter) {
    std::lock_guard lock(mutex_);
    // As for variants: the last value per id, so at most as many entries as announced ids.
    for (auto& p : parameter_changes_)
        if (p.parameter_id == parameter.parameter_id) {
            p = parameter;
            return;
        }
    parameter_changes_.push_back(parameter);
}

bool RequestQueue::requeue(protocol::ViewRequest request, std::uint64_t generation) {
    {
        std::lock_guard lock(mutex_);
        if (pending_ || closed_) return false;  // a newer request will answer it
        pending_ = std::move(request);
        pending_generation_ = generation;
    }
    ready_.notify_one();
    return true;
}

std::optional<RenderJob> RequestQueue::next() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || pending_.has_value(); });
    if (closed_) return std::nullopt;
    RenderJob job;
    job.generation = pending_generation_;
    job.request = std::move(*pending_);
    pending_.reset();
    job.settings = settings_;
    job.lights = lights_;
    job.timestep = job.request.timestep >= 0 ? job.request.timestep : timestep_;
    job.variant_changes = std::move(variant_changes_);
    variant_changes_.clear();
    job.parameter_changes = std::move(parameter_changes_);
    parameter_changes_.clear();
    return job;
}

void RequestQueue::close() {
    {
        std::lock_guard lock(mutex_);
        closed_ = true;
    }
    ready_.notify_all();
}

std::uint64_t RequestQueue::spoiled() const {
    std::lock_guard lock(mutex_);
    return spoiled_;
}

std::int32_t RequestQueue::timestep() const {
    std::lock_guard lock(mutex_);
    return timestep_;
}

}  // namespace hrr::remote
