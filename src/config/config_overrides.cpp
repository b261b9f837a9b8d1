#include "config/config_overrides.h"

#include "config/toml_reader.h"
#include "pipescan/common/input_error.h"

namespace pipescan::config {

namespace {

// Moves every entry of `from` into `into`: tables made by dotted keys merge, all else replaces.
void merge(toml::table& into, toml::table& from) {
  for (auto&& [key, node] : from) {
    toml::table* fromTable = node.as_table();
    toml::node* existing = into.get(key.str());
    if (fromTable && !fromTable->is_inline() && existing && existing->is_table()) {
      merge(*existing->as_table(), *fromTable);
      continue;
    }
    node.visit(
        [&into, &key = key](auto&& concrete) { into.insert_or_assign(key, std::move(concrete)); });
  }
}

}  // namespace

void applyConfigOverrides(toml::table& document, const std::vector<std::string>& overrides) {
  for (const std::string& text : overrides) {
    const std::string name = overrideSourceName(text);
    const auto fail = [&name](const std::string& what) {
      throw InputError(name + ": " + what +
                       "; an override is KEY=VALUE with VALUE in TOML syntax, e.g. "
                       "pipeline.queue_depth=8 or tether.endpoint=\"tcp://127.0.0.1:5560\"");
    };
    if (text.find('=') == std::string::npos) fail("no '=' between the key and the value");
    if (text.find_first_of("\r\n") != std::string::npos) fail("one override per --set");
    toml::table parsed;
    try {
      parsed = toml::parse(text, name);
    } catch (const toml::parse_error& error) {
      fail("not TOML (" + std::string(error.description()) +
           "; strings need double quotes, which the shell must keep: '...=\"text\"')");
    }
    if (parsed.empty()) fail("no key");
    merge(document, parsed);
  }
}

}  // namespace pipescan::config
