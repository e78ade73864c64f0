-- A pulse spreading over the surface from LED 0 (distances measured along the surface).
-- Distances are computed once at load time; shade() only reads them.
local dist = {}
local maxd = 0
for i = 0, mesh.count - 1 do
  dist[i] = geodesic(0, i)
  if dist[i] > maxd then maxd = dist[i] end
end
if maxd <= 0 then maxd = 1 end

local exp, hsv = math.exp, hsv
local period = period or 2.0   -- seconds per pulse (--period sets it)
local width = 0.12       -- pulse width, fraction of the farthest distance

function shade(led, t)
  local front = (t / period) % 1.0 * (1 + 2 * width) - width
  local d = dist[led.index] / maxd - front
  local v = exp(-(d * d) / (width * width))
  return hsv(0.55 + 0.3 * dist[led.index] / maxd, 0.8, v)
end
