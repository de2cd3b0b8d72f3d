// Flag syntax checked before gflags parses the command line (tools/).
//
// gflags reports an unknown flag, or a value that does not parse as the
// flag's type, with its own message and exit code 1; radiopt's tools keep 1
// for bad input files and use 2 for every usage error, naming the tool and
// the flag. CheckFlagSyntax finds those errors first, with gflags' own
// rules: "--name=value", "-name=value", "--name value", "--bool",
// "--nobool", and "--" ending the flags.
//
//   if (!radiopt_tools::CheckFlagSyntax("radiopt_solve", argc, argv)) return 2;
//   gflags::ParseCommandLineFlags(&argc, &argv, true);
#ifndef RADIOPT_TOOLS_FLAG_SYNTAX_H_
#define RADIOPT_TOOLS_FLAG_SYNTAX_H_

#include <gflags/gflags.h>

#include <iostream>
#include <string>

namespace radiopt_tools {

// Prints "<tool>: ..." naming the flag and returns false at the first
// unknown flag, missing value or value of the wrong type; true otherwise
// (flags are not changed: gflags sets them when it parses).
inline bool CheckFlagSyntax(const char* tool, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;  // Positional: the tool decides.
    const std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t eq = body.find('=');
    const std::string name = body.substr(0, eq);
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {
      // "--noflag" is false for a bool flag.
      if (eq == std::string::npos && name.compare(0, 2, "no") == 0 &&
          gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &info) && info.type == "bool")
        continue;
      std::cerr << tool << ": unknown flag --" << name << " (--help lists the flags)\n";
      return false;
    }
    std::string value;
    if (eq != std::string::npos) {
      value = body.substr(eq + 1);
    } else if (info.type == "bool") {
      continue;
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      std::cerr << tool << ": flag --" << name << " needs a value (" << info.type << ")\n";
      return false;
    }
    // Parse on a saved copy of the flags: gflags' own parser, no change left.
    gflags::FlagSaver saver;
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
      std::cerr << tool << ": flag --" << name << ": '" << value << "' is not a valid " << info.type
                << "\n";
      return false;
    }
  }
  return true;
}

}  // namespace radiopt_tools

#endif  // RADIOPT_TOOLS_FLAG_SYNTAX_H_
