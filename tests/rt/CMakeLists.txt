# rt tests (added with the real-time loop)
