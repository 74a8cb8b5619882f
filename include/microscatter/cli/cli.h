// The thin layer every command-line tool of the suite shares: one way to parse
// arguments, report errors, print JSON and show progress. Apps contain no
// science; they parse, call a library, and print.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace microscatter::cli {

// Exit codes shared by every tool (printed in each --help).
enum ExitCode : int {
    kExitOk = 0,
    kExitInvalidInput = 1,  // a value outside its domain, or malformed input data
    kExitUsage = 2,         // unknown option, missing argument, bad syntax
    kExitIo = 3,            // a file cannot be read or written
    kExitRuntime = 4,       // a backend failed (OpenCL, Embree, ...)
    kExitInternal = 5,      // a bug: please report it
};

// The "Exit codes:" paragraph for a tool's --help footer.
std::string ExitCodesHelp();

// A CLI11 app with the suite's conventions: defaults shown in --help, the exit
// codes in the footer, and --version.
void ConfigureApp(CLI::App& app);

// Parses argv and runs `body`; turns every microscatter::Error and CLI11 error
// into "tool: error: message" on stderr and the matching exit code.
int Run(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

// Prints JSON to stdout, indented, followed by a newline.
void PrintJson(const nlohmann::json& value);

// A progress bar on stderr, redrawn at most a few times a second; silent when
// stderr is not a terminal unless `force` is set (then one line per 10 %).
class ProgressBar {
  public:
    ProgressBar(std::string label, double total, bool force = false);
    ~ProgressBar();
    void Update(double done, const std::string& detail = {});
    void Finish(const std::string& detail = {});
    // A line of log above the bar (which is redrawn below it on a terminal).
    void Message(const std::string& line);

  private:
    void Draw(bool final, const std::string& detail);
    std::string label_;
    double total_;
    double done_ = 0.0;
    bool terminal_;
    bool force_;
    bool finished_ = false;
    int last_decile_ = -1;
    std::string detail_;  // the last drawn detail
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace microscatter::cli
