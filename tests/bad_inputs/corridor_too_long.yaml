perception: {crop_behind: 700}
