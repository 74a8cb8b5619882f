#include "microscatter/cli/cli.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <iostream>

#include "microscatter/core/error.h"

#ifndef MICROSCATTER_VERSION
#define MICROSCATTER_VERSION "unknown"
#endif

namespace microscatter::cli {

std::string ExitCodesHelp() {
    return "Exit codes:\n"
           "  0  success\n"
           "  1  invalid input: a value outside its domain, or malformed data in a file\n"
           "  2  usage error: unknown option, missing or malformed argument\n"
           "  3  I/O error: a file cannot be read or written\n"
           "  4  backend failure (OpenCL, Embree, ...)\n"
           "  5  internal error (a bug: please report it)\n";
}

void ConfigureApp(CLI::App& app) {
    app.option_defaults()->always_capture_default();
    app.set_version_flag("--version", std::string("microscatter ") + MICROSCATTER_VERSION);
    app.footer(ExitCodesHelp());
    app.get_formatter()->column_width(36);
}

int Run(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
    const std::string tool = app.get_name();
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << tool << ": error: " << e.what() << "\n"
                  << "Run '" << tool << " --help' for usage.\n";
        return kExitUsage;
    }
    try {
        body();
        return kExitOk;
    } catch (const InvalidArgument& e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return kExitInvalidInput;
    } catch (const DataError& e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return kExitInvalidInput;
    } catch (const IoError& e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return kExitIo;
    } catch (const RuntimeFailure& e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return kExitRuntime;
    } catch (const std::exception& e) {
        std::cerr << tool << ": internal error: " << e.what() << "\n";
        return kExitInternal;
    }
}

void PrintJson(const nlohmann::json& value) { std::cout << value.dump(2) << "\n"; }

ProgressBar::ProgressBar(std::string label, double total, bool force)
    : label_(std::move(label)),
      total_(total > 0.0 ? total : 1.0),
      terminal_(::isatty(STDERR_FILENO) != 0),
      force_(force),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
    if (!finished_ && terminal_ && done_ > 0.0) std::cerr << "\n";
}

void ProgressBar::Update(double done, const std::string& detail) {
    done_ = done;
    const auto now = std::chrono::steady_clock::now();
    if (terminal_ && now - last_draw_ < std::chrono::milliseconds(150)) return;
    last_draw_ = now;
    Draw(false, detail);
}

void ProgressBar::Finish(const std::string& detail) {
    if (finished_) return;
    done_ = total_;
    Draw(true, detail);
    finished_ = true;
}

void ProgressBar::Message(const std::string& line) {
    if (terminal_ && drawn_ && !finished_) {
        std::cerr << "\r\033[K" << line << "\n";
        Draw(false, detail_);
    } else {
        std::cerr << line << "\n";
        std::cerr.flush();
    }
}

void ProgressBar::Draw(bool final, const std::string& detail) {
    detail_ = detail;
    drawn_ = true;
    const double fraction = std::fmin(1.0, std::fmax(0.0, done_ / total_));
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string eta;
    if (!final && fraction > 0.01) {
        eta = fmt::format(" eta {:.0f} s", elapsed * (1.0 - fraction) / fraction);
    }
    if (terminal_) {
        constexpr int kWidth = 30;
        const int filled = static_cast<int>(fraction * kWidth);
        std::cerr << fmt::format("\r{} [{}{}] {:5.1f}% {:.1f} s{} {}\033[K", label_,
                                 std::string(static_cast<std::size_t>(filled), '#'),
                                 std::string(static_cast<std::size_t>(kWidth - filled), '.'),
                                 100.0 * fraction, elapsed, eta, detail);
        if (final) std::cerr << "\n";
    } else if (force_) {
        const int decile = static_cast<int>(fraction * 10.0);
        if (decile != last_decile_ || final) {
            last_decile_ = decile;
            std::cerr << fmt::format("{}: {:5.1f}% {:.1f} s {}\n", label_, 100.0 * fraction,
                                     elapsed, detail);
        }
    }
    std::cerr.flush();
}

}  // namespace microscatter::cli
