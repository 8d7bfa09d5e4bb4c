scene: wrinkling
film: {thickness: .nan}
