// SPDX-License-Identifier: Apache-2.0
// Text made safe inside XML and HTML elements and attribute values (& < > " ' as entities): the
// ParaView series files and the browser reports share it.
#pragma once

#include <string>
#include <string_view>

namespace pdem {

std::string markup_escape(std::string_view text);

}  // namespace pdem
