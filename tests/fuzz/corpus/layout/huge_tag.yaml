layouts: [{name: far, tags1: [[1e308, 0]], tags2: [[0, nan]]}]
