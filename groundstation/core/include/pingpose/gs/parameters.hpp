#pragma once
// The parameter manager's model: every key of the agent's configuration, described by the
// agent's schema (get_schema, PROTOCOL.md 4.2) and valued by its configuration (get_config).
// The operator edits values here; an edit is checked against the key's type and range at
// once, stays pending (marked) until applied, and is either sent live (the keys the schema
// marks live, through set_gains, set_colour_thresholds, set_thumbnails) or saved to a file
// the agent reads as --config ("applies after restart"). Qt-free; the panel is a view of it.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// One key as the agent's schema describes it.
struct ParamSpec {
  std::string key;   // "control.roll.kp"
  std::string type;  // number | integer | integer_list | vector3 | boolean | text | enum | unsigned
  std::string unit;  // empty: dimensionless
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::string range;  // the agent's wording, "must be >= 0"; empty: none
  std::vector<std::string> choices;
  std::string default_value;  // YAML text
  std::string live;           // the command that sets it live; empty: applies after restart
  std::string description;
};

// The schema text of get_schema (a page or the whole); the error names the entry and member
// that is wrong.
Result<std::vector<ParamSpec>> parseSchema(const std::string& yaml);

// The schema's pages as get_schema answers them, one at a time (PROTOCOL.md 4.2).
class SchemaPages {
 public:
  // A page's text (`page`, `pages`; without them: the whole schema). A page count that
  // differs from the pages kept starts over. The error names what is wrong.
  std::optional<std::string> add(const std::string& yaml);
  // The first page not yet here (0 before any); nullopt when complete.
  std::optional<std::uint16_t> missing() const;
  bool complete() const { return !pages_.empty() && !missing(); }
  // Every page's keys in page order (complete() first).
  std::vector<ParamSpec> specs() const;
  void clear() { pages_.clear(); }

 private:
  std::vector<std::optional<std::vector<ParamSpec>>> pages_;
};

// Every leaf of a configuration YAML (get_config or a --config file) as dotted key -> value
// in flow YAML ("0.4", "[0, 0, 1]", "sim"). The resolved: section is not configuration.
Result<std::map<std::string, std::string>> flattenConfig(const std::string& yaml);

// Empty when text is a value of spec (type, range, choices), else the error naming the key,
// e.g. "control.roll.kp: must be >= 0, not -5".
std::optional<std::string> checkValue(const ParamSpec& spec, const std::string& text);

// Whether two YAML values are the same value ("1" and "1.0", "[0,0,1]" and "[0, 0, 1]";
// numbers also when equal as f32, the precision of live values on the link).
bool sameValue(const std::string& a, const std::string& b);

class ParameterModel {
 public:
  void setSchema(std::vector<ParamSpec> schema);
  bool hasSchema() const { return !specs_.empty(); }
  // The agent's configuration as it is now; pending edits are kept (an edit that now equals
  // the agent's value is dropped: it has been applied, by this or another station).
  std::optional<std::string> setAgentConfig(const std::string& yaml);

  std::size_t size() const { return specs_.size(); }
  const ParamSpec& spec(std::size_t i) const { return specs_[i]; }
  std::optional<std::size_t> indexOf(const std::string& key) const;
  // The agent's value ("" before its configuration has arrived).
  std::string agentValue(std::size_t i) const;
  bool differsFromDefault(std::size_t i) const;

  // Typed by the operator: kept as pending (also when invalid, with its error, so the field
  // shows it); typing the agent's value back drops the edit. Returns the error, if any.
  std::optional<std::string> edit(const std::string& key, const std::string& text);
  void revert(const std::string& key);
  void revertAll();
  const std::map<std::string, std::string>& edits() const { return edits_; }
  std::optional<std::string> editOf(std::size_t i) const;
  std::optional<std::string> errorOf(std::size_t i) const;
  // The value shown and saved: the edit if any, else the agent's.
  std::string value(std::size_t i) const;
  std::size_t invalidEdits() const { return errors_.size(); }

  // The commands that apply the valid pending edits of live keys (one per command group: a
  // set_gains per axis, one set_colour_thresholds, one set_thumbnails), filled with the
  // agent's values for the keys not edited. Nothing while any edit is invalid.
  std::vector<protocol::CommandBody> liveCommands() const;
  // The large steps (isLargeChange) among the pending gain edits, "control.thrust.kp 6 -> 500".
  std::vector<std::string> largeGainEdits() const;
  // Pending edits of keys that apply only after a restart.
  std::vector<std::string> restartEdits() const;

  // A file pingpose-agent reads as --config: every key whose value (edits included) differs
  // from its default (only_changed) or every key, in the file's layout, each with its
  // description, unit and whether it is live as a comment. Fails while an edit is invalid.
  Result<std::string> toConfigFile(bool only_changed) const;
  // Reads such a file (or any partial configuration): each value that differs from the
  // agent's becomes a pending edit. Unknown keys and bad values are refused (nothing is
  // taken), the error naming the key. Returns how many edits it made.
  Result<std::size_t> loadConfigFile(const std::string& yaml);

 private:
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, std::string> agent_;
  std::map<std::string, std::string> edits_;
  std::map<std::string, std::string> errors_;
};

// A gain step the operator is asked about: more than `factor` times the old value, below
// 1 / factor of it, or any positive value from 0.
bool isLargeChange(double before, double after, double factor = 2.0);
// Such steps of kp, ki, kd, each as "thrust.kp 6 -> 500". The panels ask before sending them.
struct GainSet;
std::vector<std::string> largeGainChanges(const GainSet& before, const GainSet& after,
                                          double factor = 2.0);

}  // namespace pingpose::gs
