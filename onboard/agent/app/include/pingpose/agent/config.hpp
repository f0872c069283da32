#pragma once
// The agent's whole configuration: one YAML file (resources/config/default.yaml, documented
// key by key in docs/config.md) plus KEY=VALUE overrides from the command line. Keys are the
// struct field names below, SI units (the suffix says which).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/agent/core_config.hpp"
#include "pingpose/agent/mavlink_options.hpp"
#include "pingpose/agent/realtime.hpp"
#include "pingpose/agent/sim_config.hpp"
#include "pingpose/common/config_range.hpp"
#include "pingpose/common/host_port.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/protocol/validate.hpp"

namespace pingpose::agent {

enum class ClockMode { kLockstep, kRealtime };

struct LinkOptions {
  std::string listen = "0.0.0.0:14650";  // HOST:PORT; port 0 picks a free one
  std::string key_file;                  // empty: protocol::defaultKeyPath()
  double thumbnail_rate_hz = 10.0;       // 0: none
  int thumbnail_width_px = 160, thumbnail_height_px = 120;
  int jpeg_quality = 70;
  // link.bounds.*; link.bounds.volume is the core's setpoint_volume.
  protocol::CommandLimits bounds;
  std::optional<std::string> validate() const;
};

// link.listen as parsed (port 0: a free one).
std::optional<HostPort> parseListenAddress(const std::string& listen);

// The core's fields plus the application's: which vehicle and clock, the simulator, the link.
struct AgentConfig : AgentCoreConfig {
  std::string vehicle = "sim";  // vehicle.type: sim | none | mavlink
  MavlinkOptions mavlink;       // vehicle.mavlink
  ClockMode clock = ClockMode::kLockstep;
  RealtimeOptions realtime;  // agent.realtime: the loop thread's scheduling (realtime clock)
  SimSection sim;
  LinkOptions link;

  // What the link checks command arguments against.
  protocol::CommandBounds commandBounds() const { return {link.bounds, setpoint_volume}; }
  std::optional<std::string> validate() const;
};
// Reads the YAML file (empty path: built-in defaults only), applies the overrides
// ("control.roll.kp=0.8"), loads the camera and pattern files, validates. Errors name where
// the value came from and the full dotted key: "config.yaml: control.roll.kp: must be >= 0",
// or for a value from an override origins[i] (default "--set " + overrides[i]), e.g.
// "--listen 1.2.3.4:99999: link.listen: ...".
Result<AgentConfig> loadAgentConfig(const std::string& path,
                                    const std::vector<std::string>& overrides = {},
                                    const std::vector<std::string>& origins = {});

// The configuration as YAML in the layout loadAgentConfig() reads (every key), followed by a
// `resolved:` section with the camera model and pattern the agent loaded (ground stations
// draw the visible region from them; loadAgentConfig() ignores the section). For get_config
// and diagnostics.
std::string dumpAgentConfig(const AgentConfig& config);

// A numeric key of the file and the values it may take (Range::any() when unlimited).
struct ConfigKeyRange {
  std::string key;  // full dotted key, "estimator.detector.grid_step_px"
  Range range;
  bool integer = false;  // a whole number
  bool vector = false;   // a list (3 numbers unless integer), each element in range
};
// Every numeric key of the file, in file order.
std::vector<ConfigKeyRange> configRanges();

// resources/config/default.yaml in the source tree.
std::string defaultConfigPath();

// One key of the file as a parameter manager shows it (get_schema, PROTOCOL.md 4.2): the
// agent's single description of its configuration. Type, range, choices and default come
// from the visitFields() lists, the unit from the key's suffix (docs/config.md; the PID
// gains, whose names have none, from their loop), the description from the key's comment
// in resources/config/default.yaml, and which keys change while the agent runs from the
// commands that change them.
struct ConfigKeySchema {
  std::string key;   // full dotted key, "control.roll.kp"
  std::string type;  // number | integer | integer_list | vector3 | boolean | text | enum | unsigned
  std::string unit;  // "m", "rad/s", "rad/m"; empty: dimensionless or not a quantity
  std::optional<Range> range;        // number, integer, vector3 and integer_list keys
  std::vector<std::string> choices;  // enum keys
  std::string default_value;         // the built-in default as YAML ("0.4", "[0, 0, 1]")
  // The command that sets the key while the agent runs (set_gains, set_colour_thresholds,
  // set_thumbnails); empty: the key applies after a restart with --config.
  std::string live;
  std::string description;
};
// Every key of the file in file order. documented_yaml is the text of default.yaml; a key
// without a comment there gets an empty description (a test keeps none empty).
std::vector<ConfigKeySchema> configSchema(const std::string& documented_yaml);
// Reads defaultConfigPath(); the error names the file.
Result<std::vector<ConfigKeySchema>> loadConfigSchema();
// The schema as get_schema sends it: `schema_version: 1` and `keys:`, a list of maps with
// the members above (range as `min`, `max`, `min_open`, `max_open` and its text `range`).
std::string configSchemaYaml(const std::vector<ConfigKeySchema>& schema);
// The same in pages of whole keys, each at most max_bytes of key lines (one key more when a
// single line is longer), each a schema document with `page` (0-based) and `pages`: what
// get_schema's page argument selects, sized to travel in one fragment.
std::vector<std::string> configSchemaPages(const std::vector<ConfigKeySchema>& schema,
                                           std::size_t max_bytes = 1000);
// The end-of-line comment of every key of a YAML file written one key a line (default.yaml),
// by full dotted key. Section keys carry their own comment.
std::map<std::string, std::string> configComments(const std::string& yaml_text);

}  // namespace pingpose::agent
