// --help for radiopt's tools: the tool's own flags first, grouped, each with
// its type, default and description (where the unit is stated), and example
// commands. gflags' own --help lists about a hundred logging and gflags flags
// before the tool's, under the path of the build machine's source file;
// those stay under --helpfull.
//
//   const radiopt_tools::ToolHelp kHelp{"radiopt_solve", "solves ...", "radiopt_solve [flags]",
//       {{"Inputs", {"scene", "points"}}, {"Outputs", {"out", "images"}}},
//       {"radiopt_solve --scene=room.glb --out=out/room"}};
//   if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
//
// A flag defined in the tool's file but in no group is listed under "Other
// flags", so a new flag is never hidden.
#ifndef RADIOPT_TOOLS_TOOL_HELP_H_
#define RADIOPT_TOOLS_TOOL_HELP_H_

#include <gflags/gflags.h>

#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace radiopt_tools {

struct FlagGroup {
  std::string title;               // "Inputs", "Accuracy", "Outputs", ...
  std::vector<std::string> flags;  // Flag names without dashes.
};

struct ToolHelp {
  std::string tool;     // "radiopt_solve".
  std::string summary;  // One sentence: what the tool does.
  std::string usage;    // The synopsis line.
  std::vector<FlagGroup> groups;
  std::vector<std::string> examples;  // Whole commands.
};

// True when argv asks for the short help: --help, -help, --helpshort or -h.
inline bool AsksForHelp(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg == "--help" || arg == "-help" || arg == "--helpshort" || arg == "-helpshort" ||
        arg == "-h")
      return true;
  }
  return false;
}

// Writes the help of `help` to `out`. `tool_source_file` is the tool's
// __FILE__: flags defined there and in no group are listed last.
inline void PrintToolHelp(const ToolHelp& help, const std::string& tool_source_file,
                          std::ostream& out) {
  out << help.tool << ": " << help.summary << "\n\nUsage: " << help.usage << "\n";
  std::set<std::string> listed;
  auto print_flag = [&](const gflags::CommandLineFlagInfo& info) {
    std::string shown_default = info.default_value;
    if (info.type == "string") {
      shown_default = "\"" + info.default_value + "\"";
    } else if (info.type == "double") {
      // gflags prints 1e-7 as 9.9999999999999995e-08.
      std::ostringstream shortest;
      shortest << std::stod(info.default_value);
      shown_default = shortest.str();
    }
    out << "  --" << info.name << " (" << info.type << ", default " << shown_default << ")\n"
        << "      " << info.description << "\n";
    listed.insert(info.name);
  };
  for (const FlagGroup& group : help.groups) {
    out << "\n" << group.title << ":\n";
    for (const std::string& name : group.flags) {
      gflags::CommandLineFlagInfo info;
      if (gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {
        print_flag(info);
      } else {
        out << "  --" << name << " (not defined in this build)\n";
      }
    }
  }
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  bool other_heading = false;
  for (const gflags::CommandLineFlagInfo& info : all) {
    if (info.filename != tool_source_file || listed.count(info.name)) continue;
    if (!other_heading) out << "\nOther flags:\n";
    other_heading = true;
    print_flag(info);
  }
  if (!help.examples.empty()) {
    out << "\nExample" << (help.examples.size() > 1 ? "s" : "") << ":\n";
    for (const std::string& example : help.examples) out << "  " << example << "\n";
  }
  out << "\nBooleans also take --noNAME. Usage errors exit 2 naming the flag. "
         "--helpfull lists every flag, the logging library's too.\n";
}

// Prints the help to stdout and returns true when argv asks for it (the
// tool then exits 0); false otherwise.
inline bool PrintHelpIfAsked(const ToolHelp& help, const std::string& tool_source_file, int argc,
                             char** argv) {
  if (!AsksForHelp(argc, argv)) return false;
  PrintToolHelp(help, tool_source_file, std::cout);
  return true;
}

}  // namespace radiopt_tools

#endif  // RADIOPT_TOOLS_TOOL_HELP_H_
