#include "bridge_config.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "accelcal/error.hpp"
#include "topic_names.hpp"

namespace accelcal::mqtt {

namespace {

std::string where(const std::string& source, const toml::source_region& region) {
  if (region.begin.line == 0)
    return source;
  return fmt::format("{}:{}:{}", source, region.begin.line, region.begin.column);
}

// One [section]: typed reads that name file:line:col and the key on a mistake, and a final
// check that refuses keys nobody read (a typo must not silently keep a default).
class Section {
 public:
  Section(const std::string& source, const toml::table& root, std::string name)
      : source_(source), name_(std::move(name)) {
    if (const toml::node* node = root.get(name_)) {
      table_ = node->as_table();
      if (table_ == nullptr)
        throw Error(where(source_, node->source()), fmt::format("'{}' must be a table", name_));
    }
  }

  void read(const char* key, bool& out) {
    if (const toml::node* n = find(key)) {
      auto v = n->value_exact<bool>();
      if (!v)
        fail(*n, key, "must be true or false");
      out = *v;
    }
  }
  void read(const char* key, std::string& out) {
    if (const toml::node* n = find(key)) {
      auto v = n->value_exact<std::string>();
      if (!v)
        fail(*n, key, "must be a string");
      out = *v;
    }
  }
  void read(const char* key, double& out, double lo, double hi) {
    if (const toml::node* n = find(key)) {
      auto v = n->value<double>();
      if (!v || !(n->is_integer() || n->is_floating_point()) || !std::isfinite(*v))
        fail(*n, key, "must be a number");
      if (*v < lo || *v > hi)
        fail(*n, key, fmt::format("must be in [{}, {}]", lo, hi));
      out = *v;
    }
  }
  template <typename Int>
  void read(const char* key, Int& out, std::int64_t lo, std::int64_t hi) {
    if (const toml::node* n = find(key)) {
      auto v = n->value_exact<std::int64_t>();
      if (!v)
        fail(*n, key, "must be an integer");
      if (*v < lo || *v > hi)
        fail(*n, key, fmt::format("must be in [{}, {}]", lo, hi));
      out = static_cast<Int>(*v);
    }
  }
  void choice(const char* key, std::string& out, std::initializer_list<const char*> choices) {
    read(key, out);
    std::string list;
    for (const char* c : choices) {
      if (out == c)
        return;
      list += (list.empty() ? "" : ", ") + std::string(c);
    }
    fail(*find(key), key, fmt::format("\"{}\" is not one of: {}", out, list));
  }
  // Runs `problem` on a string value already read; fails at the key's place if it objects.
  template <typename Check>
  void check(const char* key, const std::string& value, Check problem) {
    if (auto why = problem(value)) {
      const toml::node* n = find(key);
      throw Error(n ? where(source_, n->source()) : source_,
                  fmt::format("[{}] {} \"{}\" {}", name_, key, value, *why));
    }
  }

  void finish() const {
    if (table_ == nullptr)
      return;
    for (const auto& [key, value] : *table_) {
      if (seen_.count(std::string(key.str())) == 0)
        throw Error(where(source_, value.source()),
                    fmt::format("unknown key '{}' in [{}]", key.str(), name_));
    }
  }

  [[noreturn]] void fail(const toml::node& node, const char* key, const std::string& what) const {
    throw Error(where(source_, node.source()), fmt::format("[{}] {}: {}", name_, key, what));
  }

 private:
  const toml::node* find(const char* key) {
    seen_.insert(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }

  const std::string& source_;
  std::string name_;
  const toml::table* table_ = nullptr;
  std::set<std::string> seen_;
};

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0)
    return "board";
  std::string id;
  for (const char* p = name; *p != '\0' && *p != '.'; ++p)  // the first label only
    id += board_id_problem(std::string(1, *p)) ? '_' : *p;
  return id.empty() ? "board" : id;
}

bool is_loopback(const std::string& address) {
  return address == "::1" || address.rfind("127.", 0) == 0 || address == "localhost";
}

}  // namespace

BridgeConfig parse_config(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(where(source, e.source()), std::string(e.description()));
  }
  BridgeConfig c;
  c.source = source;
  const std::set<std::string> sections = {"daemon",  "broker", "topics",  "samples",      "health",
                                          "command", "gpsd",   "logging", "homeassistant"};
  for (const auto& [key, value] : root) {
    if (sections.count(std::string(key.str())) == 0)
      throw Error(where(source, value.source()), fmt::format("unknown section [{}]", key.str()));
  }

  Section daemon(source, root, "daemon");
  daemon.read("socket", c.daemon.socket);
  daemon.read("reconnect_max_s", c.daemon.reconnect_max_s, 0.05, 60.0);
  daemon.finish();

  Section broker(source, root, "broker");
  broker.read("host", c.broker.host);
  broker.read("port", c.broker.port, 1, 65535);
  broker.choice("protocol", c.broker.protocol, {"v5", "v311"});
  broker.read("keepalive_s", c.broker.keepalive_s, 5, 65535);
  broker.read("client_id", c.broker.client_id);
  broker.read("credentials_file", c.broker.credentials_file);
  broker.read("tls", c.broker.tls);
  broker.read("ca_file", c.broker.ca_file);
  broker.read("cert_file", c.broker.cert_file);
  broker.read("key_file", c.broker.key_file);
  broker.read("reconnect_min_s", c.broker.reconnect_min_s, 0.01, 60.0);
  broker.read("reconnect_max_s", c.broker.reconnect_max_s, 0.01, 600.0);
  broker.read("connect_timeout_s", c.broker.connect_timeout_s, 0.5, 600.0);
  broker.read("max_inflight", c.broker.max_inflight, 1, 1000);
  broker.check("host", c.broker.host, [](const std::string& h) -> std::optional<std::string> {
    if (h.empty())
      return "is empty";
    return std::nullopt;
  });
  if (c.broker.tls && c.broker.ca_file.empty())
    throw Error(source, "[broker] tls = true needs ca_file (the CA of the broker's certificate)");
  if (c.broker.cert_file.empty() != c.broker.key_file.empty())
    throw Error(source, "[broker] cert_file and key_file go together");
  if (!c.broker.tls && (!c.broker.ca_file.empty() || !c.broker.cert_file.empty()))
    throw Error(source, "[broker] ca_file/cert_file/key_file are set but tls = false");
  if (c.broker.reconnect_max_s < c.broker.reconnect_min_s)
    throw Error(source, "[broker] reconnect_max_s is less than reconnect_min_s");
  broker.finish();

  Section topics(source, root, "topics");
  topics.read("prefix", c.topics.prefix);
  topics.read("board_id", c.topics.board_id);
  topics.check("prefix", c.topics.prefix, prefix_problem);
  if (c.topics.board_id.empty())
    c.topics.board_id = host_name();
  topics.check("board_id", c.topics.board_id, board_id_problem);
  topics.finish();
  if (c.broker.client_id.empty())
    c.broker.client_id = "accelcal-" + c.topics.board_id;

  Section samples(source, root, "samples");
  samples.choice("mode", c.samples.mode, {"batch", "mean", "off"});
  samples.read("rate_hz", c.samples.rate_hz, 0.01, 100.0);
  samples.read("max_batch", c.samples.max_batch, 1, 10000);
  samples.read("queue_messages", c.samples.queue_messages, 1, 100000);
  samples.read("qos", c.samples.qos, 0, 1);
  samples.finish();

  Section health(source, root, "health");
  health.read("interval_s", c.health.interval_s, 0.5, 3600.0);
  health.finish();

  Section command(source, root, "command");
  command.read("enable", c.command.enable);
  command.finish();
  if (c.command.enable && c.broker.credentials_file.empty() && c.broker.cert_file.empty())
    throw Error(source,
                "[command] enable = true needs an authenticated broker connection "
                "([broker] credentials_file or cert_file)");

  Section ha(source, root, "homeassistant");
  ha.read("enable", c.homeassistant.enable);
  ha.read("discovery_prefix", c.homeassistant.discovery_prefix);
  ha.check("discovery_prefix", c.homeassistant.discovery_prefix, prefix_problem);
  ha.finish();

  Section gpsd(source, root, "gpsd");
  gpsd.read("enable", c.gpsd.enable);
  gpsd.read("address", c.gpsd.address);
  gpsd.read("port", c.gpsd.port, 0, 65535);  // 0: any free port (tests)
  gpsd.read("max_clients", c.gpsd.max_clients, 1, 256);
  gpsd.read("rate_hz", c.gpsd.rate_hz, 0.0, 10000.0);
  gpsd.read("max_buffer_bytes", c.gpsd.max_buffer_bytes, 4096, 64 << 20);
  gpsd.check("address", c.gpsd.address, [](const std::string& a) -> std::optional<std::string> {
    if (!is_loopback(a))
      return "is not a loopback address (127.0.0.0/8 or ::1): the listener is for local tools";
    return std::nullopt;
  });
  gpsd.finish();

  Section logging(source, root, "logging");
  logging.choice("level", c.log_level, {"trace", "debug", "info", "warn", "error", "critical"});
  logging.finish();
  return c;
}

BridgeConfig load_config(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw SystemError(file.string(), "cannot read the configuration", errno);
  std::stringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), file.string());
}

Credentials load_credentials(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0)
    throw SystemError(file.string(), "cannot read the credentials file", errno);
  if ((st.st_mode & 077) != 0)
    throw Error(file.string(),
                fmt::format("credentials file is accessible by group or others (mode {:04o}); "
                            "make it readable by its owner only: chmod 600 {}",
                            st.st_mode & 07777, file.string()));
  if (st.st_uid != ::geteuid())
    throw Error(file.string(), fmt::format("credentials file belongs to uid {}, not to this "
                                           "user (uid {}): chown it to the user the bridge runs as",
                                           st.st_uid, ::geteuid()));
  std::ifstream in(file);
  if (!in)
    throw SystemError(file.string(), "cannot read the credentials file", errno);
  std::stringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), file.string());
  } catch (const toml::parse_error& e) {
    throw Error(where(file.string(), e.source()), std::string(e.description()));
  }
  Credentials c;
  const std::string source = file.string();
  for (const auto& [key, value] : root) {
    const std::string k(key.str());
    auto v = value.value_exact<std::string>();
    if (k != "username" && k != "password")
      throw Error(where(source, value.source()),
                  fmt::format("unknown key '{}' (username, password)", k));
    if (!v)
      throw Error(where(source, value.source()), fmt::format("{} must be a string", k));
    (k == "username" ? c.username : c.password) = *v;
  }
  if (c.username.empty())
    throw Error(source, "credentials file has no username");
  return c;
}

}  // namespace accelcal::mqtt
