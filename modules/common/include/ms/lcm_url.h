// The one place that builds LCM URLs. Every URL carries recv_buf_size: without it,
// megabyte messages (camera images) are mostly lost on loopback (docs/DESIGN.md §9).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ms {

/// Receive buffer every motionstack URL asks for.
constexpr std::size_t kRecvBufSize = 4194304;
constexpr const char* kDefaultGroup = "239.255.76.67";
constexpr int kDefaultPort = 7667;

/// A udpm URL on the given multicast group and port, ttl=0 (stays on this host) unless the
/// environment has MS_LCM_TTL=N (0..255; e.g. 1 for processes on several hosts of a LAN).
std::string udpmUrl(const std::string& group, int port);

/// The default URL: $LCM_DEFAULT_URL (with recv_buf_size added when missing) or the
/// standard group on port 7667.
std::string defaultUrl();

/// Adds recv_buf_size to a udpm URL that lacks it; other providers are returned as is.
std::string withRecvBuf(const std::string& url);

/// Isolated URLs: every run (a test, ms-scenario, ms-launch --isolated, ms-replay) gets its
/// own block of kPortBlock consecutive ports in [kIsolatedPortMin, kIsolatedPortMax), below
/// Linux's ephemeral ports (32768..60999). A block is taken only when
///   - an exclusive flock(2) on its lock file in kPortLockDir succeeds (held by an open
///     descriptor for the rest of the process, and inherited by its children, so the block
///     stays taken while any process of the run lives), and
///   - every port of the block can be bound as a UDP socket without SO_REUSEADDR (no other
///     socket on the host uses it: a run of an older build, an ephemeral sender socket).
/// The search starts at a block derived from the pid and probes the following blocks, so
/// two processes never get the same block (the old `10000 + pid % 22000` collided for pids
/// p and p + 22000).
constexpr int kPortBlock = 64;
constexpr int kIsolatedPortMin = 10048;  // a multiple of kPortBlock
constexpr int kIsolatedPortMax = 32768;
constexpr const char* kPortLockDir = "/tmp/motionstack-ports";

/// The isolated URL / base port of this process: allocated on the first call, the same
/// afterwards. Returns port -1 / an empty URL only when no block is free (message printed).
std::string isolatedUrl();
int isolatedPort();
/// A further block for this process (e.g. a retry after a failed start), held like the first.
std::string newIsolatedUrl();
/// The allocator itself: the first free block at or after block index `first_block`
/// (wrapping). Returns the base port, or -1 when every block is taken.
int allocatePortBlock(int first_block);
/// Number of blocks in the isolated range.
int isolatedBlockCount();

/// Channel placement (issue 15). With one udpm group every socket on it receives (kernel
/// copy + wake-up) every datagram of every process, and LCM drops unsubscribed channels only
/// in user space; Debian's LCM 1.3.1 has no multi-port provider. So motionstack places each
/// channel on a port derived from a *base* URL udpm://GROUP:P?OPTS:
///   - port P     ("world"): channels without a robot prefix (SIM_STATUS, PROCMAN_STATUS,
///                 tools' own channels);
///   - port P+1+2s ("robot R"): R.<TOPIC> for every topic but the heavy ones (STATE, TASK,
///                 ACTUATION, CMD_*, NODE_STATUS, ...), s = robotSlot(R);
///   - port P+2+2s ("heavy R"): R.IMAGE, R.DEPTH, R.SCAN.
/// s = FNV-1a(R) mod kRobotSlots: every process derives the same ports from the robot name
/// and the base alone. Two robots whose names share a slot share its ports (correct, only
/// less isolated). Separating by group instead of port would not help on Linux: a socket
/// bound to INADDR_ANY:port receives every group joined on that port (IP_MULTICAST_ALL).
/// Placement is off (every channel on the base URL) for non-udpm URLs and when the
/// environment has MS_LCM_PLACEMENT=flat (one group for everything: e.g. to log with a
/// plain lcm-logger, or against tools that do not place channels).
constexpr int kRobotSlots = 31;  // 1 + 2 * kRobotSlots <= kPortBlock
enum class Lane { World, Robot, Heavy };
Lane channelLane(const std::string& channel);
/// The robot of "R.TOPIC" ("" for a world channel).
std::string channelRobot(const std::string& channel);
int robotSlot(const std::string& robot);
/// Port offset from the base port: 0 world, 1 + 2s robot, 2 + 2s heavy.
int laneOffset(Lane lane, const std::string& robot);
int channelOffset(const std::string& channel);
/// Whether channels are placed for this base URL (udpm, MS_LCM_PLACEMENT != flat).
bool placementEnabled(const std::string& base_url);
/// The port of a udpm URL (udpm://GROUP:PORT?...; 7667 when absent), -1 for other providers.
int udpmPort(const std::string& url);
/// The base URL with its port moved by `offset` (recv_buf_size added when missing).
std::string urlAtOffset(const std::string& base_url, int offset);
/// The URL where `channel` lives for a base URL (the base itself when placement is off).
std::string channelUrl(const std::string& base_url, const std::string& channel);
/// The URL of robot R's control channels / heavy channels (what to give Debian's
/// lcm-logger or lcm-spy to see one robot).
std::string robotUrl(const std::string& base_url, const std::string& robot, bool heavy = false);
/// Every port offset a recorder of the whole bus listens to (just {0} when placement is off),
/// the world port (0) last.
std::vector<int> allOffsets(const std::string& base_url);
/// The port offsets of these robots' robot and heavy lanes, then the world port (0) last;
/// duplicates (robots sharing a slot) once.
std::vector<int> robotOffsets(const std::vector<std::string>& robots);
/// True when `channel` is an LCM regular expression rather than a plain channel name
/// ("." counts as plain: "R.STATE" names one channel).
bool isChannelPattern(const std::string& channel);

/// Checks that this host can carry the URL: multicast route present, kernel receive
/// buffer cap large enough. Prints one clear line with the fix for every problem to
/// stderr (once per process) and returns false if something is wrong.
bool checkTransport(const std::string& url, const std::string& program);

}  // namespace ms
