name: idle
description: "No push for 60 s: any motion is false motion from sensor noise and drift."
duration: 60.0
pushes: []
