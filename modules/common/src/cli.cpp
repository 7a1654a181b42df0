// ms::Cli on top of CLI11 (Debian libcli11-dev): CLI11 does the parsing (--opt value,
// --opt=value, -o value for options declared as "-o,--opt", repeated and multi-valued
// options, positionals); this file keeps the project's conventions around it: --help and
// --version, errors as one line naming the option (with "did you mean" for a misspelt
// one), exit 2 with the usage.
#include "ms/cli.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "ms/lcm_url.h"

#ifndef MS_VERSION
#define MS_VERSION "unknown"
#endif
#ifndef MS_GIT_HASH
#define MS_GIT_HASH "unknown"
#endif

namespace ms {

bool envSwitchOn(const char* name) {
  const char* v = std::getenv(name);
  return !(v && std::strcmp(v, "0") == 0);
}

std::string versionString() {
  return std::string(MS_VERSION) + " (git " + MS_GIT_HASH + ")";
}

namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

// The long names of an option declared as "-o,--opt" or "--opt".
std::vector<std::string> names(const std::string& decl) {
  std::vector<std::string> v;
  std::stringstream s(decl);
  std::string n;
  while (std::getline(s, n, ','))
    if (!n.empty()) v.push_back(n);
  return v;
}

}  // namespace

Cli::Cli(std::string program, std::string summary, std::string default_robot)
    : lcm_url(defaultUrl()),
      robot(std::move(default_robot)),
      program_(std::move(program)),
      summary_(std::move(summary)) {
  option("--lcm-url", "URL", "LCM URL (default: $LCM_DEFAULT_URL or the motionstack default)",
         &lcm_url);
  option("--robot", "NAME", "robot name, the prefix of its channels", &robot);
  option("--params", "FILE", "YAML parameter file", &params);
}

void Cli::flag(const std::string& name, const std::string& help, bool* out) {
  Opt o{name,
        "",
        help,
        [out](const std::string&) {
          *out = true;
          return true;
        },
        true,
        false};
  opts_.push_back(o);
}

void Cli::option(const std::string& name, const std::string& metavar, const std::string& help,
                 std::string* out) {
  opts_.push_back({name, metavar, help, [out](const std::string& v) {
                     *out = v;
                     return true;
                   }});
}

void Cli::option(const std::string& name, const std::string& metavar, const std::string& help,
                 double* out) {
  opts_.push_back({name, metavar, help, [out](const std::string& v) {
                     char* end = nullptr;
                     const double d = std::strtod(v.c_str(), &end);
                     if (v.empty() || *end != '\0' || !std::isfinite(d)) return false;
                     *out = d;
                     return true;
                   }});
}

void Cli::option(const std::string& name, const std::string& metavar, const std::string& help,
                 int* out) {
  opts_.push_back({name, metavar, help, [out](const std::string& v) {
                     char* end = nullptr;
                     const long d = std::strtol(v.c_str(), &end, 10);
                     if (v.empty() || *end != '\0') return false;
                     *out = static_cast<int>(d);
                     return true;
                   }});
}

void Cli::multi(const std::string& name, const std::string& metavar, const std::string& help,
                std::vector<std::string>* out) {
  Opt o{name, metavar, help, [out](const std::string& v) {
          out->push_back(v);
          return true;
        }};
  o.is_multi = true;
  opts_.push_back(o);
}

void Cli::positional(const std::string& name, const std::string& help, std::string* out,
                     bool required) {
  pos_.push_back({name, help, out, required});
}

void Cli::omit(std::initializer_list<const char*> common) {
  for (const char* c : common) {
    const std::string n = c;
    if (n != "--lcm-url" && n != "--robot" && n != "--params") {
      std::fprintf(stderr, "%s: Cli::omit(%s): not a common option\n", program_.c_str(), c);
      std::abort();
    }
    opts_.erase(
        std::remove_if(opts_.begin(), opts_.end(), [&](const Opt& o) { return o.name == n; }),
        opts_.end());
  }
}

bool Cli::has(const std::string& name) const {
  for (const auto& o : opts_)
    for (const auto& n : names(o.name))
      if (n == name) return true;
  return false;
}

std::string Cli::usage() const {
  std::ostringstream s;
  s << "usage: " << program_;
  for (const auto& p : pos_) s << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  s << " [options]\n"
    << summary_ << "\n\noptions:\n  --help  show this help\n  --version  print the version\n";
  for (const auto& o : opts_) {
    std::string l = "  " + o.name + (o.metavar.empty() ? "" : " " + o.metavar);
    if (l.size() < 26) l.resize(26, ' ');
    s << l << " " << o.help << "\n";
  }
  for (const auto& p : pos_) {
    std::string l = "  " + p.name;
    if (l.size() < 26) l.resize(26, ' ');
    s << l << " " << p.help << "\n";
  }
  return s.str();
}

std::string Cli::tryParse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (a == "--help" || a == "-h") return "help";
    if (a == "--version") return "version";
    // A flag given a value (--verbose=1): CLI11 would read it as a flag value.
    const auto eq = a.find('=');
    if (a.rfind("--", 0) == 0 && eq != std::string::npos)
      for (const auto& o : opts_)
        if (o.is_flag)
          for (const auto& n : names(o.name))
            if (n == a.substr(0, eq)) return "option " + n + " takes no value";
  }
  // Unknown options first (as typed, before CLI11 would assign their value to a
  // positional), with the nearest known name.
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (a.size() < 2 || a[0] != '-' || std::isdigit(static_cast<unsigned char>(a[1])) ||
        a[1] == '.')
      continue;  // a value or a negative number
    const std::string given = a.substr(0, a.find('='));
    const Opt* opt = nullptr;
    for (const auto& o : opts_)
      for (const auto& n : names(o.name))
        if (n == given) opt = &o;
    if (opt) {
      if (opt->is_flag || a.find('=') != std::string::npos) continue;
      if (opt->is_multi) {
        while (i + 1 < argc && argv[i + 1][0] != '-') ++i;
      } else {
        ++i;  // its value, whatever it looks like
      }
      continue;
    }
    std::string best;
    std::size_t best_d = 1000;
    for (const auto& o : opts_)
      for (const auto& n : names(o.name)) {
        const std::size_t d = editDistance(given, n);
        if (d < best_d) best_d = d, best = n;
      }
    std::string msg = "unknown option " + given;
    if (!best.empty() && best_d <= std::max<std::size_t>(2, given.size() / 3))
      msg += " (did you mean " + best + "?)";
    return msg;
  }
  CLI::App app{summary_, program_};
  app.set_help_flag();  // --help is handled above, with the project's usage text
  app.allow_extras();   // unknown options are reported below, with a suggestion
  std::vector<std::string> values[64];
  std::vector<CLI::Option*> cli_opts;
  if (opts_.size() + pos_.size() > 64) return "too many options declared";
  std::size_t k = 0;
  for (const auto& o : opts_) {
    CLI::Option* c = nullptr;
    if (o.is_flag) {
      c = app.add_flag(o.name, o.help);
    } else {
      c = app.add_option(o.name, values[k], o.help);
      if (o.is_multi)
        c->expected(1, CLI::detail::expected_max_vector_size);
      else
        c->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
      c->allow_extra_args(o.is_multi);
    }
    cli_opts.push_back(c);
    ++k;
  }
  // Positionals bind to a string each (a vector target makes CLI11 hand every remaining
  // positional argument to the first one).
  std::vector<CLI::Option*> cli_pos;
  std::vector<std::string> pos_values(pos_.size());
  for (std::size_t p = 0; p < pos_.size(); ++p) {
    cli_pos.push_back(app.add_option(pos_[p].name, pos_values[p], pos_[p].help));
    ++k;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::string m = e.what();
    // CLI11 says "--gain: 1 required TEXT missing"; say it the project's way.
    for (const auto& o : opts_)
      for (const auto& n : names(o.name))
        if (m.rfind(n + ":", 0) == 0 || m.find(" " + n + ":") != std::string::npos)
          return "option " + n + " needs a value";
    return m;
  }
  for (const auto& extra : app.remaining()) {
    if (extra.size() > 1 && extra[0] == '-' &&
        !std::isdigit(static_cast<unsigned char>(extra[1]))) {
      const std::string given = extra.substr(0, extra.find('='));
      std::string best;
      std::size_t best_d = 1000;
      for (const auto& o : opts_)
        for (const auto& n : names(o.name)) {
          const std::size_t d = editDistance(given, n);
          if (d < best_d) best_d = d, best = n;
        }
      std::string msg = "unknown option " + given;
      if (!best.empty() && best_d <= std::max<std::size_t>(2, given.size() / 3))
        msg += " (did you mean " + best + "?)";
      return msg;
    }
    return "unexpected argument '" + extra + "'";
  }
  // Apply in declaration order; a bad value names the option.
  k = 0;
  for (const auto& o : opts_) {
    CLI::Option* c = cli_opts[k];
    if (c->count() > 0) {
      if (o.is_flag) {
        o.set("");
      } else {
        for (const auto& v : values[k])
          if (!o.set(v)) return "bad value '" + v + "' for " + names(o.name).back();
      }
    }
    ++k;
  }
  for (std::size_t p = 0; p < pos_.size(); ++p, ++k) {
    if (cli_pos[p]->count() == 0) {
      if (pos_[p].required) return "missing argument " + pos_[p].name;
      continue;
    }
    *pos_[p].out = pos_values[p];
  }
  return "";
}

void Cli::parse(int argc, char** argv) {
  const std::string err = tryParse(argc, argv);
  if (err == "help") {
    std::fputs(usage().c_str(), stdout);
    std::exit(0);
  }
  if (err == "version") {
    std::printf("%s %s\n", program_.c_str(), versionString().c_str());
    std::exit(0);
  }
  if (!err.empty()) {
    std::fprintf(stderr, "%s: %s\n%s", program_.c_str(), err.c_str(), usage().c_str());
    std::exit(2);
  }
}

}  // namespace ms
