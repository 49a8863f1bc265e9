//! Odd-degree splines through waypoints (§4.1, §4.3.2). (being written)
