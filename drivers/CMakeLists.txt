# CAN and LCM edges (issue 3). Nothing here yet.
