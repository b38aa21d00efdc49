# Drone<->platform radio (LoRa-class serial modem); the emulator uses the same figures.
serial_port: /dev/ttyUSB0           # [device path] the modem's serial port (field)
baudrate: 57600                     # [baud] serial port speed to the modem
latency_s: 0.05                     # [s] one-way latency (emulator)
jitter_s: 0.01                      # [s] latency standard deviation (emulator)
loss: 0.02                          # [-] frame loss probability (emulator)
bandwidth_bps: 19200.0              # [bit/s] air data rate (emulator)
platform_state_rate_hz: 15.0        # [Hz] platform state frames per second (20: 86 % of the air rate with z^p at 30 Hz)
servo_aid_rate_hz: 10.0             # [Hz] the drone camera's pose for the deck's visual servo (SERVO_AID, uplink)
link_timeout_s: 1.0                 # [s] no frame for this long: link lost
