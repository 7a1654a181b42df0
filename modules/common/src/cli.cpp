#include "ms/cli.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "ms/lcm_url.h"

namespace ms {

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

std::string Cli::usage() const {
  std::ostringstream s;
  s << "usage: " << program_;
  for (const auto& p : pos_) s << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  s << " [options]\n" << summary_ << "\n\noptions:\n  --help  show this help\n";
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
  std::size_t npos = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") return "help";
    if (a.rfind("--", 0) == 0) {
      std::string value;
      bool has_value = false;
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        value = a.substr(eq + 1);
        a = a.substr(0, eq);
        has_value = true;
      }
      const Opt* opt = nullptr;
      for (const auto& o : opts_)
        if (o.name == a) opt = &o;
      if (!opt) return "unknown option " + a;
      if (opt->is_flag) {
        if (has_value) return "option " + a + " takes no value";
        opt->set("");
        continue;
      }
      if (opt->is_multi && !has_value) {
        int taken = 0;
        while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
          opt->set(argv[++i]);
          ++taken;
        }
        if (taken == 0) return "option " + a + " needs a value";
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) return "option " + a + " needs a value";
        value = argv[++i];
      }
      if (!opt->set(value)) return "bad value '" + value + "' for " + a;
      continue;
    }
    if (npos >= pos_.size()) return "unexpected argument '" + a + "'";
    *pos_[npos++].out = a;
  }
  for (std::size_t k = npos; k < pos_.size(); ++k)
    if (pos_[k].required) return "missing argument " + pos_[k].name;
  return "";
}

void Cli::parse(int argc, char** argv) {
  const std::string err = tryParse(argc, argv);
  if (err == "help") {
    std::fputs(usage().c_str(), stdout);
    std::exit(0);
  }
  if (!err.empty()) {
    std::fprintf(stderr, "%s: %s\n%s", program_.c_str(), err.c_str(), usage().c_str());
    std::exit(2);
  }
}

}  // namespace ms
