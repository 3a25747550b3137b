# the top level is a list, not a map
- version: 1
- geometry: {rectangle: {min: [0, 0], max: [1, 1]}}
