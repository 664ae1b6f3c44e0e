#pragma once
/// \file
/// \brief The transponder reply block shared by the system configuration and the scenario files.

#include <usbl/core/yaml_reader.hpp>
#include <usbl/dsp/reply.hpp>

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

namespace usbl::io {

/// \brief A transponder reply `{type: lfm|hfm|cw|bpsk|file, ...}` (docs/formats.md); reads a
/// file reply's template (a path relative to the folder of `r.source()`); checks it with
/// ReplySpec::validate()
/// and fails through `r` (file:line: key: reason). `extra_keys` are the caller's own keys
/// allowed beside the reply's (a design candidate's `name`); read_reply() leaves them alone.
[[nodiscard]] dsp::ReplySpec read_reply(const core::YamlReader& r, const YAML::Node& node, const std::string& key,
                                        const std::set<std::string>& extra_keys = {});

/// \brief The fields of a reply after its `type` and before its `taper_fraction`, as
/// read_reply() reads them (a file reply by its template's absolute path, a bpsk code by its
/// m-sequence degree and taps, or its chips).
void write_reply_fields(YAML::Emitter& out, const dsp::ReplySpec& reply);

}  // namespace usbl::io
