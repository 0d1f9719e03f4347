// The CLI's side of cfw::OutputTransaction: what every command that writes files shares.
#pragma once

#include <cfw/io.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

#include <functional>
#include <string>

namespace cfw::outputs {

// For --output, --csv, --urdf-out, --plot: an empty path would silently mean "no output" (exit 2).
CLI::Validator non_empty_path();

// The document as indented JSON text. JSON holds Unicode text only: a string or key that is not
// valid UTF-8 (a robot name, a file name) is refused naming its field (InputError, exit 2).
std::string json_text(const nlohmann::json& document);

// Runs `write` (which fills `outputs`) and commits; then prints `report`. When an output cannot be
// written at the end, the report is printed all the same (the work is not lost), then the error
// propagates (exit 2) and no output is left.
void write_then_report(OutputTransaction& outputs, const std::function<void()>& write, const std::string& report);

}  // namespace cfw::outputs
