# Format: config/README.md. Played by the built-in virtual stand in decode_all_test.sh.
name: decode-all
description: "Charged train in release; full service at t = 2 s, held to 8 s (DecodeAll expects this)."
duration: 8 s
events:
  - {t: 2 s, handle: full_service}
