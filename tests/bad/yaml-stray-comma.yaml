, points: {}
