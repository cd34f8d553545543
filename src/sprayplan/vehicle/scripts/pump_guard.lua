-- sprayplan pump guard for ArduCopter (Lua scripting, SCR_ENABLE = 1).
--
-- Once a mission's DO_SPRAYER has turned the sprayer on, ArduCopter keeps it running in any
-- flight mode: after a failsafe's RTL, or a pilot's LOITER, the pump sprays wherever the
-- vehicle flies as soon as it is faster than SPRAY_SPEED_MIN (ArduPilot issue 23927). This
-- script holds the pump and spinner outputs at their minimum PWM whenever the vehicle is
-- not in AUTO, and lets the mission drive them again when it is.
--
-- Install: copy to the autopilot's APM/scripts/ folder, set SCR_ENABLE 1, reboot.

local PUMP = 22     -- SERVOn_FUNCTION: sprayer pump
local SPINNER = 23  -- SERVOn_FUNCTION: sprayer spinner
local AUTO = 3      -- ArduCopter's AUTO mode number
local PERIOD_MS = 50

local function off_outside_auto()
  if vehicle:get_mode() ~= AUTO then
    for _, output in ipairs({PUMP, SPINNER}) do
      local channel = SRV_Channels:find_channel(output)
      if channel then
        local minimum = param:get(string.format("SERVO%d_MIN", channel + 1)) or 1000
        SRV_Channels:set_output_pwm_chan_timeout(channel, math.floor(minimum), 4 * PERIOD_MS)
      end
    end
  end
  return off_outside_auto, PERIOD_MS
end

gcs:send_text(6, "sprayplan pump guard: pump held off outside AUTO")
return off_outside_auto, PERIOD_MS
