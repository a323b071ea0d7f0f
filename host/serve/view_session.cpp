#include "host/serve/view_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <spdlog/spdlog.h>

#include "host/error.h"
#include "host/image_io/image_writers.h"
#include "host/protocol/scene_message.h"
#include "host/render/frame_setup.h"
#include "host/scene/scene_parser.h"
#include "host/serve/page_messages.h"
#include "host/study/quality_choice.h"

namespace bc {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
Clock::duration duration_of(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

json error_message(const std::optional<std::int64_t>& id, const std::string& why) {
  json m{{"type", "error"}, {"message", why}};
  m["id"] = id ? json(*id) : json(nullptr);
  return m;
}

json settings_json(const Scene& s) {
  return {{"step", s.render.step},
          {"tau", s.render.tau},
          {"tile_format", to_string(s.render.tile_format)},
          {"shading", s.shading.enabled},
          {"preintegrated", s.render.preintegrated}};
}

}  // namespace

ViewSession::ViewSession(const Scene& scene, VolumeFacts facts, std::unique_ptr<FrameSource> frames,
                         std::shared_ptr<const VolumeSource> volume, SessionOptions options)
    : initial_(scene),
      facts_(std::move(facts)),
      frames_(std::move(frames)),
      volume_(std::move(volume)),
      o_(std::move(options)),
      scene_(scene),
      model_(o_.coarse_budget_s) {}

ViewSession::~ViewSession() { stop(); }

void ViewSession::set_listener(Listener listener) {
  std::lock_guard lock(listener_mutex_);
  listener_ = std::move(listener);
}

void ViewSession::start() {
  if (!thread_.joinable()) thread_ = std::jthread([this] { loop(); });
}

void ViewSession::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ViewSession::emit(const json& m, const std::string* png) {
  std::lock_guard lock(listener_mutex_);
  if (listener_) listener_(m, png);
}

json ViewSession::receive(std::string_view text) {
  std::optional<std::int64_t> id;
  json scene_message;
  try {
    const PageMessage m = parse_page_message(text, id);
    std::lock_guard lock(mutex_);
    if (const auto* e = std::get_if<EditRequest>(&m.request)) {
      const json current = bc::scene_document(scene_);
      const json merged = merge_scene_edit(current, e->set);
      Scene next = parse_scene(merged, "edit", o_.base_dir);
      // contract §15: an absurd frame is refused now, not when it is rendered.
      const ValueRange window = next.window ? ValueRange{(*next.window)[0], (*next.window)[1]} : facts_.default_window;
      (void)FrameSetup(next, facts_.info, window);
      if (bc::scene_document(next) == current) {  // nothing changes: no new frame
        json ack{{"type", "ack"}, {"version", version_.load()}};
        ack["id"] = id ? json(*id) : json(nullptr);
        return ack;
      }
      scene_ = std::move(next);
    } else if (const auto* q = std::get_if<QualityRequest>(&m.request)) {
      quality_psnr_ = q->psnr;
      if (!q->psnr) {
        quality_render_.reset();
        quality_done_for_.reset();
        quality_report_ = nullptr;
      }
    } else {
      scene_.camera = initial_.camera;
    }
    const std::uint64_t v = ++version_;
    const auto now = Clock::now();
    const bool in_a_drag = now - last_change_ < duration_of(o_.stream_gap_s);
    last_change_ = now;
    exact_not_before_ = in_a_drag ? now + duration_of(o_.settle_s) : now;
    scene_message = {
        {"type", "scene"}, {"version", v}, {"scene", bc::scene_document(scene_)}, {"quality", quality_report_}};
  } catch (const std::exception& e) {
    return error_message(id, e.what());
  }
  changed_.notify_all();
  emit(scene_message);
  json ack{{"type", "ack"}, {"version", scene_message["version"]}};
  ack["id"] = id ? json(*id) : json(nullptr);
  return ack;
}

json ViewSession::hello() const {
  std::lock_guard lock(mutex_);
  const VolumeInfo& info = facts_.info;
  return {{"type", "hello"},
          {"version", version_.load()},
          {"scene", bc::scene_document(scene_)},
          {"quality", quality_report_},
          {"volume", {{"dims", info.dims}, {"type", to_string(info.type)}, {"description", facts_.description}}},
          {"window", {facts_.window.lo, facts_.window.hi}},
          {"default_window", {facts_.default_window.lo, facts_.default_window.hi}},
          {"histogram", {{"lo", facts_.window.lo}, {"hi", facts_.window.hi}, {"counts", facts_.histogram}}},
          {"coarse_budget_ms", o_.coarse_budget_s * 1e3},
          {"shared", true}};
}

Scene ViewSession::effective_scene() const {
  Scene s = scene_;
  if (quality_render_) {
    s.render.step = quality_render_->step;
    s.render.tau = quality_render_->tau;
    s.render.tile_format = quality_render_->tile_format;
    s.render.preintegrated = quality_render_->preintegrated;
  }
  return s;
}

json ViewSession::scene_document() const {
  std::lock_guard lock(mutex_);
  return bc::scene_document(effective_scene());
}

std::shared_ptr<const ShownFrame> ViewSession::shown() const {
  std::lock_guard lock(mutex_);
  return shown_;
}

bool ViewSession::wait_for_exact(double timeout_s) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [&] { return exact_version_ == version_.load() && shown_ && shown_->exact; });
}

std::vector<FrameRecord> ViewSession::records() const {
  std::lock_guard lock(mutex_);
  return records_;
}

void ViewSession::apply_quality_choice() {
  std::optional<double> target;
  Scene scene;
  {
    std::lock_guard lock(mutex_);
    if (!quality_psnr_ || quality_done_for_ == quality_psnr_) return;
    target = quality_psnr_;
    scene = scene_;
  }
  json report;
  RenderSettings chosen;
  try {
    if (!volume_) throw Error("no volume is open in this process for the quality preview");
    const QualityChoice q = choose_settings(scene, *volume_, *target, o_.quality_renderer, o_.device);
    chosen = q.render;
    report = {{"psnr", *target},
              {"predicted_psnr", q.predicted_psnr},
              {"met", q.met},
              {"chosen",
               {{"step", q.render.step},
                {"tau", q.render.tau},
                {"tile_format", to_string(q.render.tile_format)},
                {"preintegrated", q.render.preintegrated}}}};
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    quality_psnr_.reset();
    emit(error_message(std::nullopt, std::string("quality: ") + e.what()));
    return;
  }
  json scene_message;
  {
    std::lock_guard lock(mutex_);
    if (quality_psnr_ != target) return;  // changed while the preview ran: the next loop redoes it
    quality_done_for_ = target;
    quality_render_ = chosen;
    quality_report_ = report;
    scene_message = {
        {"type", "scene"}, {"version", version_.load()}, {"scene", bc::scene_document(scene_)}, {"quality", report}};
  }
  emit(scene_message);
}

std::optional<ViewSession::Work> ViewSession::next_work() {
  const std::uint64_t v = version_.load();
  if (exact_version_ == v) return std::nullopt;
  Scene scene = effective_scene();
  if (coarse_version_ != v) {
    coarse_version_ = v;
    if (const auto c = model_.choose()) {
      scene.image.width = std::max(1, (scene.image.width + c->scale - 1) / c->scale);
      scene.image.height = std::max(1, (scene.image.height + c->scale - 1) / c->scale);
      scene.render.step *= c->step_factor;
      return Work{v, std::move(scene), c};
    }
  }
  return Work{v, std::move(scene), std::nullopt};
}

void ViewSession::loop() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      for (;;) {
        if (stop_) return;
        const std::uint64_t v = version_.load();
        if (exact_version_ != v) {
          if (coarse_version_ != v || Clock::now() >= exact_not_before_) break;
          changed_.wait_until(lock, exact_not_before_);  // the exact frame, once a drag is still
          continue;
        }
        changed_.wait(lock);
      }
    }
    apply_quality_choice();
    std::optional<Work> w;
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      w = next_work();
    }
    if (w) render(*w);
  }
}

void ViewSession::render(const Work& w) {
  const auto t0 = Clock::now();
  const std::uint64_t number = next_frame_++;
  const bool exact = !w.coarse;
  const double coarse_limit = 3 * o_.coarse_budget_s;
  // An exact frame gives way to any change at once. A coarse frame is short by construction and
  // is what the page shows during a drag: it gives way only when it overruns its budget badly,
  // else no image would ever reach a page that changes the view faster than a frame takes.
  const std::function<bool()> superseded = [&] {
    if (stop_) return true;
    if (version_.load() == w.version) return false;
    return exact || seconds_since(t0) > coarse_limit;
  };
  // At most every 100 ms, but the first brick done is always told: a frame shorter than that
  // would otherwise show no progress at all before its image.
  auto last_progress = Clock::time_point{};
  bool told_started = false;
  const std::function<void(int, int)> progress = [&](int done, int total) {
    const bool first_done = done > 0 && !told_started;
    if (!first_done && Clock::now() - last_progress < std::chrono::milliseconds(100)) return;
    told_started = told_started || done > 0;
    last_progress = Clock::now();
    emit({{"type", "progress"},
          {"frame", number},
          {"kind", exact ? "exact" : "coarse"},
          {"version", w.version},
          {"done", done},
          {"total", total}});
  };
  FrameRecord record{number, w.version, exact, false, false, 0, 0};
  ManagedFrame f;
  try {
    f = frames_->render(w.scene, superseded, progress);
  } catch (const std::exception& e) {
    record.failed = true;
    record.seconds = seconds_since(t0);
    spdlog::error("serve: frame {} failed: {}", number, e.what());
    {
      std::lock_guard lock(mutex_);
      records_.push_back(record);
      if (version_.load() == w.version) exact_version_ = w.version;  // nothing more until the next change
    }
    changed_.notify_all();
    emit(error_message(std::nullopt, "frame " + std::to_string(number) + ": " + e.what()));
    return;
  }
  record.seconds = seconds_since(t0);
  record.late_results = f.late_results;
  if (f.superseded) {
    record.superseded = true;
    std::lock_guard lock(mutex_);
    records_.push_back(record);
    ++superseded_;
    return;
  }
  {
    std::lock_guard lock(mutex_);
    records_.push_back(record);
  }
  publish(w, number, std::move(f), record.seconds);
}

void ViewSession::publish(const Work& w, std::uint64_t number, ManagedFrame f, double seconds) {
  auto shown = std::make_shared<ShownFrame>();
  shown->exact = !w.coarse;
  shown->version = w.version;
  shown->scene = w.scene;
  shown->background = w.scene.image.background;
  shown->png = encode_png(f.output.image, shown->background, false, true);
  shown->image = std::move(f.output.image);
  json agents = json::array();
  const double wall = std::max(1e-9, f.output.stats.wall_seconds);
  for (const AgentReport& a : f.agents)
    agents.push_back(
        {{"name", a.name}, {"kind", a.kind}, {"jobs", a.jobs}, {"copies", a.copies}, {"busy", a.busy_seconds / wall}});
  {
    std::lock_guard lock(mutex_);
    if (w.coarse)
      model_.coarse_frame(*w.coarse, seconds);
    else
      model_.exact_frame(seconds);
    shown->message = {{"type", "frame"},
                      {"frame", number},
                      {"kind", w.coarse ? "coarse" : "exact"},
                      {"version", w.version},
                      {"width", shown->image.width},
                      {"height", shown->image.height},
                      {"scale", w.coarse ? w.coarse->scale : 1},
                      {"step_factor", w.coarse ? w.coarse->step_factor : 1},
                      {"predicted_seconds", w.coarse ? w.coarse->predicted_s : model_.predict(1, 1)},
                      {"settings", settings_json(w.scene)},
                      {"seconds", seconds},
                      {"bricks", f.output.stats.bricks_total},
                      {"agents", agents},
                      {"lost", f.agents_lost},
                      {"late", f.late_results},
                      {"superseded", superseded_}};
    shown_ = shown;
  }
  emit(shown->message, &shown->png);
  // After the pages were told: whoever waits for the exact frame finds it sent.
  if (!w.coarse) {
    std::lock_guard lock(mutex_);
    exact_version_ = w.version;
  }
  changed_.notify_all();
}

}  // namespace bc
