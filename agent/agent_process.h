#pragma once
// `brickcast agent`: connects a DEALER to the manager's ROUTER, says hello, loads the scenes it
// is sent and renders the jobs it is given, several in flight. Heartbeats both ways (the
// zguide's Paranoid Pirate): when the manager goes quiet for `liveness` intervals the agent
// reconnects with exponential backoff.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/protocol/curve_keys.h"

namespace bc {

// The brick cache an agent keeps unless told otherwise (`brickcast agent --brick-cache`); tools
// that size a run's memory use it too.
constexpr std::uint64_t kDefaultBrickCacheBytes = std::uint64_t(1) << 30;

struct AgentOptions {
  std::string endpoint;
  std::string device = "cpu";  // "cpu", "vulkan" (default device) or a Vulkan device name
  int inflight = 2;            // jobs the manager may queue here
  int threads = 0;             // CPU renderer threads (0: all)
  double heartbeat_s = 1.0;
  int liveness = 3;
  double reconnect_max_s = 16.0;
  std::optional<double> give_up_s = 300;  // exit when the manager stays unreachable this long (empty: never)
  std::optional<CurveKeys> curve;         // this agent's key pair
  std::string server_public_key;          // the manager's, with curve
  // Bricks read in Shared mode, kept for later jobs and frames up to this many bytes (LRU);
  // an agent reads only the bricks it is sent jobs for.
  std::uint64_t cache_bytes = kDefaultBrickCacheBytes;
  // Folders whose files a manager may make this agent read (Shared mode): a manager, or whoever
  // binds its port after it dies, must not make the agent open any file it can read. Empty: the
  // current directory's tree for a loopback manager, nothing for a remote one.
  std::vector<std::filesystem::path> data_roots;
  // contract §5: send only the part of each tile that holds non-zero pixels. Fewer bytes and
  // less compositing where footprints have wide empty borders (colin27 0.56 -> 0.61 of
  // in-process), but slower on loopback where they do not (ml256 0.73 -> 0.62): off by default.
  bool crop_tiles = false;
};

// The roots in force for `o`: its own, or the default above.
std::vector<std::filesystem::path> effective_data_roots(const AgentOptions& o);

// The largest frame an agent accepts: a brick's inline voxels (512^3 float32 with ghost layers
// fits) or a job's alpha over the largest image (host/render/frame_setup.h kMaxImagePixels).
constexpr std::int64_t kAgentMaxFrameBytes = (std::int64_t(1) << 30) + (std::int64_t(1) << 16);

// Returns the process exit status: 0 after the manager said bye, 1 after giving up.
int run_agent(const AgentOptions& options);

}  // namespace bc
