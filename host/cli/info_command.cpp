// `brickcast info FILE|SCENE [--json]`: what a volume is and what a frame of its scene would cost,
// before rendering anything: the header (dims, type, byte order, spacing, origin, orientation),
// the value range and a histogram, the bricks and how many the transfer function leaves empty
// (the brick ranges of host/volume, computed once and cached as render does), the caches, and
// estimates of memory and samples per frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/cli/commands.h"
#include "host/error.h"
#include "host/render/brick_visibility.h"
#include "host/render/domain_samples.h"
#include "host/render/frame_setup.h"
#include "host/scene/camera_framing.h"
#include "host/scene/volume_file_scene.h"
#include "host/volume/brick_grid.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/decoded_copy.h"
#include "host/volume/itk_volume_source.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

namespace {

using nlohmann::json;

struct InfoOptions {
  std::string input;
  bool json_out = false;
  int bins = 32;
  std::vector<std::string> overrides;
};

json vec3_json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

std::string mib(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1 << 20));
  return buf;
}

json header_json(const Scene& scene, const VolumeInfo& info) {
  const VolumeSpec& spec = scene.volume;
  json j = {{"dims", {info.dims[0], info.dims[1], info.dims[2]}},
            {"type", to_string(info.type)},
            {"spacing", vec3_json(info.spacing)},
            {"origin", vec3_json(info.origin)}};
  switch (spec.kind) {
    case VolumeSpec::Kind::File: {
      const FileHeaderFacts f = read_file_header_facts(spec);
      j["source"] = spec.path.string();
      j["format"] = f.format;
      j["byte_order"] = f.byte_order;
      j["encoding"] = f.encoding;
      j["orientation"] = f.orientation;
      j["direction"] = f.direction;
      std::error_code ec;
      j["file_bytes"] = std::filesystem::file_size(spec.path, ec);
      break;
    }
    case VolumeSpec::Kind::Raw:
      j["source"] = spec.path.string();
      j["format"] = "raw";
      j["byte_order"] = voxel_size(info.type) == 1        ? "not applicable"
                        : spec.endian == std::endian::big ? "big"
                                                          : "little";
      j["encoding"] = "raw (read in place)";
      break;
    case VolumeSpec::Kind::Hdf5:
      j["source"] = spec.path.string() + (spec.dataset.empty() ? "" : ":" + spec.dataset);
      j["format"] = "HDF5";
      j["byte_order"] = "converted by libhdf5";
      j["encoding"] = "hyperslabs (read by box)";
      break;
    case VolumeSpec::Kind::Zarr:
      j["source"] = spec.path.string();
      j["format"] = "Zarr v2 (level " + std::to_string(spec.level) + ")";
      j["byte_order"] = "the array's dtype";
      j["encoding"] = "chunks (decoded by box)";
      break;
    case VolumeSpec::Kind::Dicom:
      j["source"] = spec.path.string();
      j["format"] = "DICOM series";
      j["byte_order"] = "native (decoded)";
      j["encoding"] = "slices (decoded into memory)";
      break;
    case VolumeSpec::Kind::Procedural:
      j["source"] = spec.procedural;
      j["format"] = "procedural";
      j["byte_order"] = "native (computed in memory)";
      j["encoding"] = "computed";
      break;
  }
  return j;
}

json build_report(const InfoOptions& o) {
  Scene scene = load_scene_or_volume(o.input, o.overrides);
  const VolumeSpec& spec = scene.volume;
  const VolumeInfo header = read_volume_info(spec);
  const BrickGrid grid(header.dims, scene.render.brick_size);
  json report = {{"input", o.input}, {"volume", header_json(scene, header)}};

  // The caches as they were before this command (it may create the ranges cache below).
  const auto ranges_file = cached_brick_ranges_file(spec, grid);
  const auto decoded = existing_decoded_copy(spec);
  report["cache"] = {{"brick_ranges", ranges_file ? json(ranges_file->string()) : json(nullptr)},
                     {"decoded_copy", decoded ? json(decoded->string()) : json(nullptr)}};

  const auto volume = open_volume(spec);
  const BrickSurvey survey = brick_survey(spec, *volume, grid);
  const std::vector<BrickValueRange>& ranges = survey.ranges;
  const ValueRange data = window_of_ranges(ranges);
  bool pos_inf = false, neg_inf = false;
  for (const BrickValueRange& r : ranges) {
    pos_inf = pos_inf || r.pos_inf;
    neg_inf = neg_inf || r.neg_inf;
  }
  const ValueRange default_w = default_window(spec, *volume, &ranges);
  const bool from_histogram = bool(scene.histogram_tf);
  resolve_histogram_tf(scene, survey.histogram, default_w);  // contract §2.1, as render resolves it
  const FrameSetup frame(scene, header, default_w);
  report["values"] = {{"min", data.lo}, {"max", data.hi}, {"has_pos_inf", pos_inf}, {"has_neg_inf", neg_inf}};
  report["window"] = {{"lo", frame.window.lo},
                      {"hi", frame.window.hi},
                      {"from", scene.window ? "scene (or its transfer function)" : "the volume (contract §1.1)"}};
  const std::vector<std::uint64_t> counts = value_histogram(*volume, data, o.bins);
  report["histogram"] = {{"lo", data.lo}, {"hi", data.hi}, {"counts", counts}};

  std::int64_t empty = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id)
    if (brick_is_empty(ranges, grid, grid.index(id), frame)) ++empty;
  report["bricks"] = {{"brick_size", grid.brick_size()},
                      {"counts", grid.counts()},
                      {"total", grid.brick_count()},
                      {"empty_under_transfer_function", empty},
                      {"transfer_function_points", scene.transfer_function.points().size()},
                      {"transfer_function_from_histogram", from_histogram}};

  // Memory: the grid in its own type; one brick with its ghost layers (what a job holds); the
  // image the manager accumulates (RGBA32F) and the tiles of one frame at most (every brick's
  // footprint the whole image is the worst case; typically far less).
  const double voxel_bytes = double(header.point_count()) * double(voxel_size(header.type));
  const std::int64_t side = grid.brick_size() + 1 + 2 * frame.ghost;
  const double brick_bytes =
      double(std::min(side, header.dims[0]) * std::min(side, header.dims[1]) * std::min(side, header.dims[2])) *
      double(voxel_size(header.type));
  const double pixels = double(scene.image.width) * double(scene.image.height);
  report["memory"] = {
      {"volume_bytes", voxel_bytes},
      {"brick_bytes", brick_bytes},
      {"image_bytes", pixels * 16},
      {"decoded_in_memory", spec.kind == VolumeSpec::Kind::File &&
                                report["volume"]["encoding"].get<std::string>().rfind("compressed", 0) == 0}};
  report["frame"] = {{"width", scene.image.width},
                     {"height", scene.image.height},
                     {"step", scene.render.step},
                     {"samples_in_volume", samples_in_domain(frame)},
                     {"camera", camera_json(scene.camera)}};
  if (scene.framing) report["frame"]["view"] = scene.framing->view;
  return report;
}

void print_text(const json& r, int bins) {
  const json& v = r["volume"];
  std::printf("%s\n", r["input"].get<std::string>().c_str());
  std::printf("  source      %s (%s, %s)\n", v["source"].get<std::string>().c_str(),
              v["format"].get<std::string>().c_str(), v["encoding"].get<std::string>().c_str());
  std::printf("  dims        %lld x %lld x %lld, %s, byte order %s\n", v["dims"][0].get<long long>(),
              v["dims"][1].get<long long>(), v["dims"][2].get<long long>(), v["type"].get<std::string>().c_str(),
              v["byte_order"].get<std::string>().c_str());
  std::printf("  spacing     %g %g %g   origin %g %g %g\n", v["spacing"][0].get<double>(),
              v["spacing"][1].get<double>(), v["spacing"][2].get<double>(), v["origin"][0].get<double>(),
              v["origin"][1].get<double>(), v["origin"][2].get<double>());
  if (v.contains("orientation"))
    std::printf(
        "  orientation %s (grid axes in LPS letters; brickcast renders in grid axes, so the named views are "
        "anatomical when this is LPS)\n",
        v["orientation"].get<std::string>().c_str());
  const json& val = r["values"];
  std::printf("  values      %g .. %g%s%s   window %g .. %g (%s)\n", val["min"].get<double>(), val["max"].get<double>(),
              val["has_pos_inf"].get<bool>() ? ", +Inf" : "", val["has_neg_inf"].get<bool>() ? ", -Inf" : "",
              r["window"]["lo"].get<double>(), r["window"]["hi"].get<double>(),
              r["window"]["from"].get<std::string>().c_str());
  // Bars on a log scale: a scan's background bin would flatten everything else.
  const auto& counts = r["histogram"]["counts"];
  const double lo = r["histogram"]["lo"].get<double>(), hi = r["histogram"]["hi"].get<double>();
  double top = 0;
  for (const auto& c : counts) top = std::max(top, std::log1p(c.get<double>()));
  std::printf("  histogram   (sampled slices, log scale)\n");
  for (int i = 0; i < int(counts.size()); ++i) {
    const double c = counts[i].get<double>();
    const int bar = top > 0 ? int(std::lround(40 * std::log1p(c) / top)) : 0;
    std::printf("  %12.5g  %-40s %.0f\n", lo + (hi - lo) * i / bins, std::string(bar, '#').c_str(), c);
  }
  const json& b = r["bricks"];
  std::printf("  bricks      %lld (%lld x %lld x %lld of %lld cells), %lld empty under the transfer function\n",
              b["total"].get<long long>(), b["counts"][0].get<long long>(), b["counts"][1].get<long long>(),
              b["counts"][2].get<long long>(), b["brick_size"].get<long long>(),
              b["empty_under_transfer_function"].get<long long>());
  const json& c = r["cache"];
  std::printf("  caches      brick ranges: %s; decoded copy: %s\n",
              v["format"] == "procedural"   ? "not kept for a procedural volume (computed now)"
              : c["brick_ranges"].is_null() ? "none before this command (computed now and kept)"
                                            : c["brick_ranges"].get<std::string>().c_str(),
              c["decoded_copy"].is_null() ? "none" : c["decoded_copy"].get<std::string>().c_str());
  const json& m = r["memory"];
  std::printf("  memory      volume %s%s, one brick %s, image %s\n", mib(m["volume_bytes"].get<double>()).c_str(),
              m["decoded_in_memory"].get<bool>() ? " (decoded whole, or once into the decoded copy)" : "",
              mib(m["brick_bytes"].get<double>()).c_str(), mib(m["image_bytes"].get<double>()).c_str());
  const json& f = r["frame"];
  std::printf("  frame       %dx%d, step %g: %.2f M samples in the volume (before skipping and termination)\n",
              f["width"].get<int>(), f["height"].get<int>(), f["step"].get<double>(),
              f["samples_in_volume"].get<double>() * 1e-6);
  std::printf("  camera      %s\n", f["camera"].dump().c_str());
}

}  // namespace

void register_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Describe a volume file or scene: header, values, histogram, bricks, caches, cost of a frame");
  cmd->add_option("input", o->input, "Scene JSON or volume file (NIfTI, NRRD, MetaImage)")->required();
  cmd->add_flag("--json", o->json_out, "Print the report as JSON");
  cmd->add_option("--bins", o->bins, "Histogram bins")->check(CLI::Range(1, 4096));
  cmd->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON");
  cmd->callback([o] {
    const json report = build_report(*o);
    if (o->json_out)
      std::printf("%s\n", report.dump(2).c_str());
    else
      print_text(report, o->bins);
  });
}

}  // namespace bc::cli
