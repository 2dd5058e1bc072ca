// The names of Boost.Beast and Asio the service's code uses (internal to serve/).
#pragma once
#include <boost/asio.hpp>
#include <boost/beast.hpp>

namespace talkhead::serve {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

}  // namespace talkhead::serve
